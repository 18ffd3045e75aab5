#pragma once
// Comparing a rendered PNG with a committed baseline (VTK's vtkImageDifference).

#include <filesystem>
#include <string>

namespace tnav::viz::test
{

/// The tolerance of every rendering test: vtkImageDifference with its default per-pixel
/// threshold, no shift and no averaging, and a thresholded error (GetThresholdedError()) of at
/// most this. Identical renders give 0 (llvmpipe is deterministic: Render.IsDeterministic); the
/// demo turned by 0.3 deg gives about 118 (Render.AThirdOfADegreeCameraTurnIsMeasured), so 1 lets
/// a handful of pixels differ and nothing more.
inline constexpr double kImageThreshold = 1.0;

/// Folder of the baselines (tests/viz/baselines) and of failed renders (build/Testing/Temporary).
[[nodiscard]] std::filesystem::path baseline_dir();
[[nodiscard]] std::filesystem::path output_dir();

/// Compares `render` with `baseline_dir() / name`. On a mismatch (or a missing baseline) copies
/// the render to `output_dir() / name` and writes `<stem>.diff.png` beside it, and returns a
/// message saying so; on a match returns "".
[[nodiscard]] std::string compare_to_baseline(const std::filesystem::path& render, const std::string& name,
  double threshold = kImageThreshold);

/// vtkImageDifference's thresholded error between two PNGs (as above), or -1 when sizes differ.
[[nodiscard]] double image_error(const std::filesystem::path& a, const std::filesystem::path& b,
  const std::filesystem::path& diff_png = {});

/// A fresh temporary folder for one test.
[[nodiscard]] std::filesystem::path temp_dir(const std::string& test_name);

} // namespace tnav::viz::test
