#pragma once
/// @file
/// An off-screen VTK render window on an EGL surfaceless context (Mesa), for machines with no X
/// server. Debian's VTK 9.1 is built for X only; this small vtkGenericOpenGLRenderWindow subclass
/// brings its own context (docs/developer-guide.md, "Off-screen rendering"). It touches protected VTK 9.1
/// internals (`Initialized`, `GlewInitValid`, `MaximumHardwareLineWidth`): keep it in this one
/// file pair, covered by tests/viz/egl_window_test.cpp.

#include <vtkGenericOpenGLRenderWindow.h>

#include <string>

namespace tnav::viz::detail
{

/// The EGL surfaceless window. Call `create_context()` once, right after `New()`: it returns
/// false (with `error()` saying why) when no EGL display, config or context can be had; the window
/// must not be rendered then.
class EglRenderWindow : public vtkGenericOpenGLRenderWindow
{
public:
  static EglRenderWindow* New();
  vtkTypeMacro(EglRenderWindow, vtkGenericOpenGLRenderWindow)

  /// Opens the surfaceless display, makes a 3.2 core context current and lets VTK adopt it.
  bool create_context();
  [[nodiscard]] const std::string& error() const { return error_; }

  void MakeCurrent() override;
  bool IsCurrent() override;
  int SupportsOpenGL() override { return context_ != nullptr ? 1 : 0; }
  vtkTypeBool IsDirect() override { return 1; }
  void Frame() override {}
  /// Surfaceless framebuffers report 0 bits; vtkPropPicker refuses to pick unless told 8 bits.
  int GetColorBufferSizes(int* rgba) override;
  /// glewInit() returns GLEW_ERROR_NO_GLX_DISPLAY under EGL after loading every GL pointer (glvnd
  /// shares the dispatch); accept it and finish VTK's own set-up (line widths) here.
  void OpenGLInitContext() override;
  void Finalize() override;

protected:
  EglRenderWindow() = default;
  ~EglRenderWindow() override;

private:
  void release();

  void* display_ = nullptr; // EGLDisplay
  void* context_ = nullptr; // EGLContext
  std::string error_;

public:
  EglRenderWindow(const EglRenderWindow&) = delete;
  void operator=(const EglRenderWindow&) = delete;
};

} // namespace tnav::viz::detail
