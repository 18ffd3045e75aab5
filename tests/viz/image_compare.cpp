#include "image_compare.hpp"

#include <vtkImageData.h>
#include <vtkImageDifference.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>

#include <fmt/format.h>

#include <unistd.h>

namespace tnav::viz::test
{

std::filesystem::path baseline_dir()
{
  return TNAV_VIZ_BASELINE_DIR;
}

std::filesystem::path output_dir()
{
  std::filesystem::path dir = TNAV_VIZ_OUTPUT_DIR;
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path temp_dir(const std::string& test_name)
{
  std::filesystem::path dir = std::filesystem::temp_directory_path() / fmt::format("tnav-viz-{}-{}", test_name, ::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

double image_error(const std::filesystem::path& a, const std::filesystem::path& b, const std::filesystem::path& diff_png)
{
  vtkNew<vtkPNGReader> ra;
  ra->SetFileName(a.string().c_str());
  ra->Update();
  vtkNew<vtkPNGReader> rb;
  rb->SetFileName(b.string().c_str());
  rb->Update();
  int da[3];
  int db[3];
  ra->GetOutput()->GetDimensions(da);
  rb->GetOutput()->GetDimensions(db);
  if (da[0] != db[0] || da[1] != db[1])
  {
    return -1;
  }
  vtkNew<vtkImageDifference> diff;
  diff->SetInputConnection(ra->GetOutputPort());
  diff->SetImageConnection(rb->GetOutputPort());
  diff->AllowShiftOff();
  diff->AveragingOff();
  diff->Update();
  if (!diff_png.empty())
  {
    vtkNew<vtkPNGWriter> w;
    w->SetFileName(diff_png.string().c_str());
    w->SetInputConnection(diff->GetOutputPort());
    w->Write();
  }
  return diff->GetThresholdedError();
}

std::string compare_to_baseline(const std::filesystem::path& render, const std::string& name, double threshold)
{
  const std::filesystem::path baseline = baseline_dir() / name;
  const std::filesystem::path kept = output_dir() / name;
  if (!std::filesystem::exists(baseline))
  {
    std::filesystem::copy_file(render, kept, std::filesystem::copy_options::overwrite_existing);
    return fmt::format("no baseline {}: the render is at {}; look at it, then copy it there", baseline.string(),
      kept.string());
  }
  const std::filesystem::path diff = output_dir() / (std::filesystem::path(name).stem().string() + ".diff.png");
  const double error = image_error(render, baseline, diff);
  if (error >= 0 && error <= threshold)
  {
    std::filesystem::remove(diff);
    return "";
  }
  std::filesystem::copy_file(render, kept, std::filesystem::copy_options::overwrite_existing);
  return fmt::format("{} differs from {}: thresholded error {} (allowed {}{}); render {}, difference {}", render.string(),
    baseline.string(), error, threshold, error < 0 ? ", sizes differ" : "", kept.string(), diff.string());
}

} // namespace tnav::viz::test
