#pragma once
/// @file
/// Where the render windows come from (internal). See tnav/viz/render.hpp.

#include <tnav/viz/render.hpp>

#include <vtkRenderWindow.h>
#include <vtkSmartPointer.h>

namespace tnav::viz::detail
{

/// An off-screen window of `size`: EGL first, then an off-screen X window if a display answers.
/// `method` receives which one. Throws RenderError when neither works.
[[nodiscard]] vtkSmartPointer<vtkRenderWindow> make_offscreen_window(ImageSize size, std::string* method = nullptr);

/// An on-screen X window; throws RenderError when no X display answers.
[[nodiscard]] vtkSmartPointer<vtkRenderWindow> make_onscreen_window(ImageSize size);

/// GL_RENDERER and GL_VERSION of a window that has rendered once.
[[nodiscard]] RendererInfo renderer_info(vtkRenderWindow* window, std::string method);

/// Writes what `window` shows to a PNG without rendering again. Throws RenderError.
void write_png(vtkRenderWindow* window, const std::filesystem::path& png);

} // namespace tnav::viz::detail
