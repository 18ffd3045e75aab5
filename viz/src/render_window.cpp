#include "render_window.hpp"

#include "egl_render_window.hpp"

#include <tnav/core/parse.hpp>

#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLState.h>
#include <vtkPNGWriter.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>

#include <X11/Xlib.h>
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cstdlib>
#include <thread>

namespace tnav::viz
{

bool x_display_available()
{
  const char* name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0')
  {
    return false;
  }
  // A server that resets when its last client leaves (Xvfb without -noreset) refuses connections
  // for a moment after one: try again briefly before calling the display unreachable.
  for (int attempt = 0; attempt < 3; ++attempt)
  {
    if (attempt > 0)
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (Display* display = XOpenDisplay(name); display != nullptr)
    {
      XCloseDisplay(display);
      return true;
    }
  }
  return false;
}

ImageSize parse_image_size(std::string_view text, std::string_view field)
{
  const auto x = text.find_first_of("xX");
  ImageSize size{0, 0};
  bool ok = x != std::string_view::npos;
  if (ok)
  {
    const std::string_view w = text.substr(0, x);
    const std::string_view h = text.substr(x + 1);
    ok = std::from_chars(w.data(), w.data() + w.size(), size.width).ptr == w.data() + w.size() && !w.empty() &&
      std::from_chars(h.data(), h.data() + h.size(), size.height).ptr == h.data() + h.size() && !h.empty();
  }
  if (!ok || size.width < 16 || size.height < 16 || size.width > 8192 || size.height > 8192)
  {
    throw ParseError(fmt::format("{}: '{}' is not a picture size (expected WxH in pixels, each in [16, 8192], "
                                 "e.g. 1280x800)",
      field, text));
  }
  return size;
}

RendererInfo offscreen_renderer_info()
{
  std::string method;
  vtkSmartPointer<vtkRenderWindow> window = detail::make_offscreen_window({64, 64}, &method);
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  window->Render();
  return detail::renderer_info(window, method);
}

namespace detail
{

vtkSmartPointer<vtkRenderWindow> make_offscreen_window(ImageSize size, std::string* method)
{
  const char* forced = std::getenv("TNAV_OFFSCREEN");
  const std::string force = forced != nullptr ? forced : "";
  if (!force.empty() && force != "egl" && force != "x11")
  {
    throw RenderError(fmt::format("TNAV_OFFSCREEN='{}' (expected egl or x11, or unset)", force));
  }
  std::string egl_error = "not tried (TNAV_OFFSCREEN=x11)";
  if (force != "x11")
  {
    vtkNew<EglRenderWindow> egl;
    if (egl->create_context())
    {
      egl->SetSize(size.width, size.height);
      egl->SetMultiSamples(0);
      if (method != nullptr)
      {
        *method = "EGL surfaceless";
      }
      return egl;
    }
    egl_error = egl->error();
  }
  if (force != "egl" && x_display_available())
  {
    auto window = vtkSmartPointer<vtkRenderWindow>::New();
    window->SetOffScreenRendering(1);
    window->SetSize(size.width, size.height);
    window->SetMultiSamples(0);
    if (method != nullptr)
    {
      *method = "X11 off-screen";
    }
    return window;
  }
  throw RenderError(fmt::format("cannot render off-screen: EGL: {}; X11: {} (install libegl1 and "
                                "libegl-mesa0, or run under an X server such as xvfb-run)",
    egl_error, force == "egl" ? "not tried (TNAV_OFFSCREEN=egl)" : "no display answers (DISPLAY unset or unreachable)"));
}

vtkSmartPointer<vtkRenderWindow> make_onscreen_window(ImageSize size)
{
  if (!x_display_available())
  {
    throw RenderError("cannot open a window: no X display answers (DISPLAY is unset or unreachable); "
                      "use 'tnav snapshot' for a picture without a display");
  }
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetSize(size.width, size.height);
  window->SetMultiSamples(0);
  return window;
}

RendererInfo renderer_info(vtkRenderWindow* window, std::string method)
{
  RendererInfo info;
  info.method = std::move(method);
  if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window); gl != nullptr && gl->GetState() != nullptr)
  {
    info.renderer = gl->GetState()->GetRenderer();
    info.version = gl->GetState()->GetVersion();
  }
  return info;
}

void write_png(vtkRenderWindow* window, const std::filesystem::path& png)
{
  const std::filesystem::path folder = png.has_parent_path() ? png.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
  {
    throw RenderError(fmt::format("{}: cannot write the picture: folder '{}' does not exist", png.string(),
      folder.string()));
  }
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png.string().c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0)
  {
    std::filesystem::remove(png, ec); // nothing half-written
    throw RenderError(fmt::format("{}: the PNG could not be written", png.string()));
  }
}

} // namespace detail
} // namespace tnav::viz
