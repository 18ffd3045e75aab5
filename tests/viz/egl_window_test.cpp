// The EGL surfaceless window (viz/src/egl_render_window.cpp) and the choice of off-screen way.

#include "egl_render_window.hpp"
#include "render_window.hpp"

#include <tnav/viz/render.hpp>

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkOpenGLState.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

namespace tnav::viz
{
namespace
{

// Sets an environment variable for one scope.
class ScopedEnv
{
public:
  ScopedEnv(const char* name, const char* value)
    : name_(name)
  {
    if (const char* old = std::getenv(name))
    {
      old_ = old;
    }
    if (value != nullptr)
    {
      setenv(name, value, 1);
    }
    else
    {
      unsetenv(name);
    }
  }
  ~ScopedEnv()
  {
    if (old_)
    {
      setenv(name_, old_->c_str(), 1);
    }
    else
    {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(EglWindow, RendersWithMesaAndReadsBackPixels)
{
  vtkNew<detail::EglRenderWindow> window;
  ASSERT_TRUE(window->create_context()) << window->error();
  window->SetSize(64, 48);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(0, 0, 1);
  vtkNew<vtkSphereSource> sphere;
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1, 0, 0);
  actor->GetProperty()->LightingOff();
  renderer->AddActor(actor);
  window->AddRenderer(renderer);
  window->Render();

  EXPECT_NE(window->GetState()->GetRenderer().find("llvmpipe"), std::string::npos)
    << "renderer: " << window->GetState()->GetRenderer();
  int rgba[4];
  EXPECT_EQ(window->GetColorBufferSizes(rgba), 32);
  EXPECT_GT(window->GetMaximumHardwareLineWidth(), 1.0f) << "the base class's line-width set-up was skipped";

  vtkNew<vtkUnsignedCharArray> pixels;
  ASSERT_EQ(window->GetPixelData(0, 0, 63, 47, 0, pixels.Get(), 0), 1);
  const unsigned char* corner = pixels->GetPointer(0);
  EXPECT_EQ(corner[0], 0);
  EXPECT_EQ(corner[2], 255); // background
  const unsigned char* centre = pixels->GetPointer(3 * (24 * 64 + 32));
  EXPECT_EQ(centre[0], 255); // the sphere
  EXPECT_EQ(centre[2], 0);
}

TEST(EglWindow, TwoWindowsInOneProcess)
{
  for (int i = 0; i < 2; ++i)
  {
    vtkNew<detail::EglRenderWindow> window;
    ASSERT_TRUE(window->create_context()) << window->error();
    vtkNew<vtkRenderer> renderer;
    window->AddRenderer(renderer);
    window->SetSize(32, 32);
    window->Render();
    window->RemoveRenderer(renderer);
  }
}

TEST(Offscreen, ReportsTheRenderer)
{
  ScopedEnv force("TNAV_OFFSCREEN", "egl");
  const RendererInfo info = offscreen_renderer_info();
  EXPECT_EQ(info.method, "EGL surfaceless");
  EXPECT_NE(info.renderer.find("llvmpipe"), std::string::npos) << info.renderer;
  EXPECT_FALSE(info.version.empty());
}

TEST(Offscreen, NoEglAndNoDisplayIsAClearErrorNotAnAbort)
{
  ScopedEnv force("TNAV_OFFSCREEN", "x11"); // EGL not tried: as on a machine without it
  ScopedEnv display("DISPLAY", nullptr);
  try
  {
    (void)detail::make_offscreen_window({64, 64});
    FAIL() << "expected a RenderError";
  }
  catch (const RenderError& e)
  {
    EXPECT_NE(std::string(e.what()).find("cannot render off-screen"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no display"), std::string::npos) << e.what();
  }
}

TEST(Offscreen, NoDisplayForAWindowIsAClearError)
{
  ScopedEnv display("DISPLAY", nullptr);
  EXPECT_FALSE(x_display_available());
  EXPECT_THROW((void)detail::make_onscreen_window({64, 64}), RenderError);
}

TEST(Offscreen, UnknownForcedMethodIsRefused)
{
  ScopedEnv force("TNAV_OFFSCREEN", "osmesa");
  EXPECT_THROW((void)detail::make_offscreen_window({64, 64}), RenderError);
}

} // namespace
} // namespace tnav::viz
