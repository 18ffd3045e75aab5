#pragma once
/// @file
/// Off-screen snapshots of a scene, and what the off-screen OpenGL is. No VTK here.
///
/// Off-screen rendering uses an EGL surfaceless context on Mesa (no X server needed); when that
/// fails and an X display is reachable, an off-screen X window. `TNAV_OFFSCREEN=egl` or `=x11`
/// forces one of the two. With neither, a RenderError says so: VTK's X window is never created
/// without a display (it would abort()).

#include <tnav/core/error.hpp>
#include <tnav/viz/scene.hpp>

#include <filesystem>
#include <string>

namespace tnav::viz
{

/// No OpenGL context could be had (no EGL, no display), or an image could not be written.
class RenderError : public Error
{
public:
  using Error::Error;
};

/// What renders off-screen in this process.
struct RendererInfo
{
  std::string method;   ///< "EGL surfaceless" or "X11 off-screen"
  std::string renderer; ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version;  ///< GL_VERSION
};

/// Creates an off-screen context once and reports it. Throws RenderError when there is none.
[[nodiscard]] RendererInfo offscreen_renderer_info();

/// True when an X display can be opened (`DISPLAY` is set and answers).
[[nodiscard]] bool x_display_available();

/// A picture's size in pixels.
struct ImageSize
{
  int width = 1280;
  int height = 800;
};

/// `WxH` with both in [16, 8192]; throws tnav::ParseError naming `field` otherwise.
[[nodiscard]] ImageSize parse_image_size(std::string_view text, std::string_view field);

struct SnapshotOptions
{
  ImageSize size;
  SceneOptions scene;
};

/// How long a snapshot took (seconds) and what drew it.
struct SnapshotStats
{
  double build_seconds = 0;  ///< scene set-up: VTK data, actors
  double render_seconds = 0; ///< first render (shader compilation included)
  double write_seconds = 0;  ///< read-back and PNG encoding
  RendererInfo renderer;
};

/// Renders `scene` off-screen and writes it to `png` (the folder must exist). Throws RenderError
/// when there is no off-screen context or the file cannot be written.
SnapshotStats write_snapshot(const SceneData& scene, const SnapshotOptions& options, const std::filesystem::path& png);

} // namespace tnav::viz
