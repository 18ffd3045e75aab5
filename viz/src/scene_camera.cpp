// SceneView's camera (scene_view_parts.hpp): the view presets, display coordinates and picking.
#include "scene_view_parts.hpp"

#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkRenderer.h>

#include <tnav/core/terrain.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace tnav::viz::detail
{

void SceneView::apply_view(ViewPreset view)
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  camera->SetViewAngle(30);
  const Vector3 centre(
    0.5 * (bounds_[0] + bounds_[1]), 0.5 * (bounds_[2] + bounds_[3]), 0.5 * (bounds_[4] + bounds_[5]));
  double b[6] = {bounds_[0], bounds_[1], bounds_[2], bounds_[3], std::min(bounds_[4], ground_), bounds_[5]};
  if (view == ViewPreset::observer && station_enu_.empty())
  {
    view = ViewPreset::iso; // no observer to look from
  }
  options_.view = view;
  axes_->SetVisibility(view != ViewPreset::observer); // they would stand in the observer's face
  switch (view)
  {
  case ViewPreset::top:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x(), centre.y(), centre.z() + 1);
    camera->SetViewUp(0, 1, 0);
    break;
  case ViewPreset::iso:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x() - 0.5, centre.y() - 0.75, centre.z() + 0.6);
    camera->SetViewUp(0, 0, 1);
    break;
  case ViewPreset::side:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x(), centre.y() - 1, centre.z() + 0.12);
    camera->SetViewUp(0, 0, 1);
    break;
  case ViewPreset::observer:
  {
    // Over the observer's shoulder: a little behind and above the first station, looking along
    // its heading and slightly down, so the ground, the lines of sight and the targets show.
    const double h = data_.observers.front().heading * std::numbers::pi / 180;
    const double across = std::max(bounds_[1] - bounds_[0], bounds_[3] - bounds_[2]);
    const Vector3 ahead(std::sin(h), std::cos(h), 0);
    const Vector3 eye = station_enu_.front() - ahead * (across * 0.08) + Vector3(0, 0, across * 0.06);
    const Vector3 look = station_enu_.front() + ahead * (across * 0.5);
    camera->SetPosition(eye.x(), eye.y(), eye.z());
    camera->SetFocalPoint(look.x(), look.y(), look.z());
    camera->SetViewUp(0, 0, 1);
    camera->SetViewAngle(55);
    renderer_->ResetCameraClippingRange();
    refresh_info();
    return;
  }
  }
  if (view == ViewPreset::top)
  {
    // Fit the horizontal extent exactly: the bounding sphere VTK fits would waste the corners.
    const double aspect = static_cast<double>(size_.width) / std::max(1, size_.height);
    const double half = 1.12 * std::max(0.5 * (b[3] - b[2]), 0.5 * (b[1] - b[0]) / aspect);
    const double distance = half / std::tan(0.5 * camera->GetViewAngle() * std::numbers::pi / 180);
    camera->SetPosition(centre.x(), centre.y(), b[5] + distance);
    camera->SetFocalPoint(centre.x(), centre.y(), b[5]);
  }
  else
  {
    renderer_->ResetCamera(b);
    camera->Zoom(1.15);
  }
  renderer_->ResetCameraClippingRange();
  refresh_info();
}

std::optional<std::array<double, 2>> SceneView::display_of(const Vector3& enu) const
{
  const int* size = renderer_->GetSize();
  const double aspect = size[1] > 0 ? static_cast<double>(size[0]) / size[1] : 1.0;
  vtkMatrix4x4* m = renderer_->GetActiveCamera()->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  const double in[4] = {enu.x(), enu.y(), enu.z(), 1};
  double out[4];
  m->MultiplyPoint(in, out);
  if (out[3] <= 0)
  {
    return std::nullopt;
  }
  const double* vp = renderer_->GetViewport();
  const int* origin = renderer_->GetOrigin();
  (void)vp;
  return std::array<double, 2>{
    origin[0] + (out[0] / out[3] + 1) * 0.5 * size[0], origin[1] + (out[1] / out[3] + 1) * 0.5 * size[1]};
}

std::optional<std::size_t> SceneView::pick_target(double x, double y, double radius) const
{
  const int* size = renderer_->GetSize();
  const double aspect = size[1] > 0 ? static_cast<double>(size[0]) / size[1] : 1.0;
  vtkMatrix4x4* m = renderer_->GetActiveCamera()->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  const int* origin = renderer_->GetOrigin();
  std::optional<std::size_t> best;
  double best_d2 = radius * radius;
  double best_depth = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < target_enu_.size(); ++i)
  {
    const double in[4] = {target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z(), 1};
    double out[4];
    m->MultiplyPoint(in, out);
    if (out[3] <= 0)
    {
      continue;
    }
    const double dx = origin[0] + (out[0] / out[3] + 1) * 0.5 * size[0] - x;
    const double dy = origin[1] + (out[1] / out[3] + 1) * 0.5 * size[1] - y;
    const double d2 = dx * dx + dy * dy;
    const double depth = out[2] / out[3];
    if (d2 < best_d2 - 1e-9 || (d2 <= best_d2 + 1e-9 && best && depth < best_depth))
    {
      best = i;
      best_d2 = d2;
      best_depth = depth;
    }
  }
  return best;
}

} // namespace tnav::viz::detail

namespace tnav::viz::detail
{
namespace
{

constexpr double kDegree = std::numbers::pi / 180;

Vector3 vec(const double* v)
{
  return {v[0], v[1], v[2]};
}

// The ray under display position (x, y), from the near to the far clipping plane (world points).
std::pair<Vector3, Vector3> cursor_ray(vtkRenderer* renderer, double x, double y)
{
  auto world = [&](double z) {
    renderer->SetDisplayPoint(x, y, z);
    renderer->DisplayToWorld();
    double w[4];
    renderer->GetWorldPoint(w);
    const double s = w[3] != 0 ? 1.0 / w[3] : 1.0;
    return Vector3(w[0] * s, w[1] * s, w[2] * s);
  };
  return {world(0), world(1)};
}

} // namespace

double SceneView::metres_per_pixel(const Vector3& enu) const
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  const int* size = renderer_->GetSize();
  const double h = std::max(1, size[1]);
  if (camera->GetParallelProjection() != 0)
  {
    return 2 * camera->GetParallelScale() / h;
  }
  const Vector3 dop = vec(camera->GetDirectionOfProjection()).normalized();
  const double depth = std::max(1e-6, (enu - vec(camera->GetPosition())).dot(dop));
  return 2 * depth * std::tan(0.5 * camera->GetViewAngle() * kDegree) / h;
}

Vector3 SceneView::camera_up() const
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vector3 dop = vec(camera->GetDirectionOfProjection()).normalized();
  const Vector3 up = vec(camera->GetViewUp());
  return (up - dop * up.dot(dop)).normalized();
}

Vector3 SceneView::camera_right() const
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  return vec(camera->GetDirectionOfProjection()).normalized().cross(camera_up()).normalized();
}

double SceneView::camera_elevation() const
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vector3 d = vec(camera->GetPosition()) - vec(camera->GetFocalPoint());
  return std::asin(std::clamp(d.normalized().z(), -1.0, 1.0)) / kDegree;
}

void SceneView::zoom_at(double x, double y, double factor)
{
  if (!(factor > 0) || !std::isfinite(factor))
  {
    return;
  }
  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vector3 eye = vec(camera->GetPosition());
  const Vector3 focal = vec(camera->GetFocalPoint());
  const auto [near, far] = cursor_ray(renderer_, x, y);
  const Vector3 ray = (far - near).normalized();
  if (!ray.allFinite())
  {
    return;
  }
  // The zoom's centre: where the ray meets the ground in front of the camera, else the point of
  // the ray at the focal point's depth. Any point of the ray would keep the cursor's point under
  // the cursor (the camera is scaled about a point on its ray); this one sets a natural speed.
  const Vector3 dop = vec(camera->GetDirectionOfProjection()).normalized();
  Vector3 centre = near + ray * ((focal - near).dot(dop) / std::max(1e-9, ray.dot(dop)));
  if (ray.z() < -1e-6)
  {
    const double t = (ground_ - near.z()) / ray.z();
    if (t > 0 && std::isfinite(t))
    {
      centre = near + ray * t;
    }
  }
  // Limits: not nearer than 0.5 m to the centre, not farther than 50 survey extents.
  const double across = std::max(bounds_[1] - bounds_[0], bounds_[3] - bounds_[2]);
  const double distance = (eye - centre).norm();
  const double wanted = std::clamp(distance / factor, 0.5, 50 * across);
  if (!(distance > 0) || std::abs(wanted - distance) < 1e-12)
  {
    return;
  }
  const double k = wanted / distance;
  const Vector3 e = centre + (eye - centre) * k;
  const Vector3 f = centre + (focal - centre) * k;
  camera->SetPosition(e.x(), e.y(), e.z());
  camera->SetFocalPoint(f.x(), f.y(), f.z());
  renderer_->ResetCameraClippingRange();
}

std::optional<Vector3> SceneView::pick_ground(double x, double y) const
{
  const auto [near, far] = cursor_ray(renderer_, x, y);
  const Vector3 ray = far - near;
  if (!ray.allFinite() || !(ray.norm() > 0))
  {
    return std::nullopt;
  }
  if (data_.ground && data_.ground->heights)
  {
    // The first stretch of the ray below the height model starts where it meets the surface.
    const std::vector<Obstruction> below = terrain_obstructions(*data_.ground->heights, near, far, 0.0);
    if (!below.empty())
    {
      // Found between samples a quarter of a cell apart (linearly interpolated): refined by
      // bisection on the height above the surface within a cell of there.
      const HeightGrid& grid = *data_.ground->heights;
      const Vector3 dir = ray.normalized();
      const double cell = std::min(grid.dx, grid.dy);
      auto above = [&](double t) {
        const Vector3 q = near + dir * t;
        return q.z() - grid.height_at(q.x(), q.y());
      };
      double a = std::max(0.0, below.front().from - cell);
      double b = below.front().from + cell;
      if (above(a) > 0 && above(b) < 0)
      {
        for (int k = 0; k < 50; ++k)
        {
          const double m = 0.5 * (a + b);
          (above(m) > 0 ? a : b) = m;
        }
        return near + dir * (0.5 * (a + b));
      }
      return near + dir * below.front().from;
    }
  }
  if (ray.z() >= -1e-12)
  {
    return std::nullopt; // level or upwards: it never meets the plane in front of the camera
  }
  const double t = (ground_ - near.z()) / ray.z();
  if (!(t >= 0) || !std::isfinite(t))
  {
    return std::nullopt;
  }
  return near + ray * t;
}

void SceneView::centre_on(const Vector3& enu)
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vector3 offset = vec(camera->GetPosition()) - vec(camera->GetFocalPoint());
  const Vector3 e = enu + offset;
  camera->SetFocalPoint(enu.x(), enu.y(), enu.z());
  camera->SetPosition(e.x(), e.y(), e.z());
  renderer_->ResetCameraClippingRange();
}

void SceneView::orbit(double d_azimuth_deg, double d_elevation_deg)
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  const Vector3 focal = vec(camera->GetFocalPoint());
  const Vector3 d = vec(camera->GetPosition()) - focal;
  const double r = d.norm();
  if (!(r > 0))
  {
    return;
  }
  double el = std::asin(std::clamp(d.z() / r, -1.0, 1.0));
  // The azimuth of the camera seen from the focal point; looking straight down it is the one the
  // view-up points away from.
  double az = std::hypot(d.x(), d.y()) > 1e-9 * r ? std::atan2(d.x(), d.y()) : 0;
  if (std::hypot(d.x(), d.y()) <= 1e-6 * r)
  {
    const Vector3 up = vec(camera->GetViewUp());
    az = std::atan2(-up.x(), -up.y());
  }
  el = std::clamp(el + d_elevation_deg * kDegree, kMinElevationDeg * kDegree, std::numbers::pi / 2);
  az += d_azimuth_deg * kDegree;
  const Vector3 dir(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  const Vector3 up(-std::sin(el) * std::sin(az), -std::sin(el) * std::cos(az), std::cos(el));
  const Vector3 e = focal + dir * r;
  camera->SetPosition(e.x(), e.y(), e.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  renderer_->ResetCameraClippingRange();
}

} // namespace tnav::viz::detail
