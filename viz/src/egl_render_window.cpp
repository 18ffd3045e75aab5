#include "egl_render_window.hpp"

#include <vtkObjectFactory.h>
#include <vtk_glew.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <fmt/format.h>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>

#include <cstdlib>
#include <string>
#endif

namespace tnav::viz::detail
{
namespace
{

#if defined(__SANITIZE_ADDRESS__)
// AddressSanitizer builds only: keep Mesa's software driver loaded until the process ends. Mesa
// dlcloses swrast_dri.so when the EGL display goes, and LeakSanitizer, which looks at exit, then
// cannot name the library its process-lifetime allocations came from ("<unknown module>"), so
// tests/viz/lsan.supp cannot suppress them and every rendering test failed with 112 bytes leaked.
void keep_mesa_driver_loaded()
{
  static const bool done = [] {
    const char* env = std::getenv("LIBGL_DRIVERS_PATH");
    std::string dir = env != nullptr && *env != '\0' ? std::string(env) : std::string(TNAV_MESA_DRI_DIR);
    dir = dir.substr(0, dir.find(':'));
    // The handle is kept on purpose (RTLD_NODELETE: never unloaded).
    (void)dlopen((dir + "/swrast_dri.so").c_str(), RTLD_NOW | RTLD_NODELETE);
    return true;
  }();
  (void)done;
}
#else
void keep_mesa_driver_loaded() {}
#endif

} // namespace

vtkStandardNewMacro(EglRenderWindow);

EglRenderWindow::~EglRenderWindow()
{
  // VTK frees its GL resources in Finalize(), which needs the context still current.
  Finalize();
}

void EglRenderWindow::Finalize()
{
  if (context_ != nullptr)
  {
    MakeCurrent();
    Superclass::Finalize(); // releases the renderers' GL resources
  }
  release();
}

void EglRenderWindow::release()
{
  if (display_ != nullptr)
  {
    auto* display = static_cast<EGLDisplay>(display_);
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != nullptr)
    {
      eglDestroyContext(display, static_cast<EGLContext>(context_));
    }
    eglTerminate(display);
  }
  display_ = nullptr;
  context_ = nullptr;
  Initialized = false;
  Mapped = 0;
}

bool EglRenderWindow::create_context()
{
  keep_mesa_driver_loaded();
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
    eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr)
  {
    error_ = "EGL has no eglGetPlatformDisplayEXT (install libegl1 and Mesa's libegl-mesa0)";
    return false;
  }
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0;
  EGLint minor = 0;
  if (display == EGL_NO_DISPLAY || eglInitialize(display, &major, &minor) != EGL_TRUE)
  {
    error_ = fmt::format("no EGL surfaceless display (EGL error 0x{:x}; install Mesa's libegl-mesa0)",
      static_cast<unsigned>(eglGetError()));
    return false;
  }
  display_ = display;
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
    EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &count) != EGL_TRUE || count < 1 ||
    eglBindAPI(EGL_OPENGL_API) != EGL_TRUE)
  {
    error_ = fmt::format("EGL {}.{} has no desktop OpenGL configuration", major, minor);
    release();
    return false;
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 2,
    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT ||
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE)
  {
    error_ = fmt::format("EGL could not make an OpenGL 3.2 core context current (EGL error 0x{:x})",
      static_cast<unsigned>(eglGetError()));
    if (context != EGL_NO_CONTEXT)
    {
      eglDestroyContext(display, context);
    }
    release();
    return false;
  }
  context_ = context;

  SetOffScreenRendering(1);
  SetReadyForRendering(true);
  SetMapped(1);
  SetIsCurrent(true);
  if (!InitializeFromCurrentContext() || !Initialized)
  {
    error_ = "VTK could not initialise OpenGL on the EGL context";
    release();
    return false;
  }
  return true;
}

void EglRenderWindow::MakeCurrent()
{
  if (context_ != nullptr && eglGetCurrentContext() != static_cast<EGLContext>(context_))
  {
    eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
      static_cast<EGLContext>(context_));
  }
}

bool EglRenderWindow::IsCurrent()
{
  return context_ != nullptr && eglGetCurrentContext() == static_cast<EGLContext>(context_);
}

int EglRenderWindow::GetColorBufferSizes(int* rgba)
{
  if (rgba == nullptr)
  {
    return 0;
  }
  rgba[0] = rgba[1] = rgba[2] = rgba[3] = 8;
  return 32;
}

void EglRenderWindow::OpenGLInitContext()
{
  if (!Initialized)
  {
    const GLenum result = glewInit();
    if (result != GLEW_OK && result != GLEW_ERROR_NO_GLX_DISPLAY)
    {
      vtkErrorMacro("GLEW could not be initialised on the EGL context: "
        << reinterpret_cast<const char*>(glewGetErrorString(result)));
      return;
    }
    if (!GLEW_VERSION_3_2)
    {
      vtkErrorMacro("the EGL context does not provide OpenGL 3.2");
      return;
    }
    GlewInitValid = true;
    Initialized = true;
    // What the base class does after a successful glewInit(), which it skips under EGL.
    GLfloat range[2] = {1, 1};
    MaximumHardwareLineWidth = 1;
    glGetFloatv(LineSmoothing ? GL_SMOOTH_LINE_WIDTH_RANGE : GL_ALIASED_LINE_WIDTH_RANGE, range);
    if (glGetError() == GL_NO_ERROR)
    {
      MaximumHardwareLineWidth = range[1];
    }
  }
  Superclass::OpenGLInitContext();
}

} // namespace tnav::viz::detail
