// The ground under the survey: the SceneGround grid as triangles, draped with its image or, with
// none, shaded by height; and the stretches of the lines of sight below it, dashed red
// (scene_view.hpp).

#include "scene_view.hpp"
#include "scene_view_parts.hpp"

#include <tnav/core/terrain.hpp>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLegendBoxActor.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace tnav::viz::detail
{

void SceneView::build_ground()
{
  if (!data_.ground)
  {
    return;
  }
  const SceneGround& g = *data_.ground;
  const auto n = static_cast<std::size_t>(g.columns) * static_cast<std::size_t>(g.rows);
  if (g.columns < 2 || g.rows < 2 || g.enu.size() != n || (!g.texture.empty() && g.texture.size() != n) ||
      (!g.rgb.empty() && g.rgb.size() != static_cast<std::size_t>(g.image_width) * static_cast<std::size_t>(g.image_height) * 3))
  {
    throw Error("scene ground: its grid, texture coordinates and image do not match in size");
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vector3& p = g.enu[i];
    points->SetPoint(static_cast<vtkIdType>(i), std::isfinite(p.z()) ? p.x() : 0.0, std::isfinite(p.z()) ? p.y() : 0.0,
      std::isfinite(p.z()) ? p.z() : 0.0);
    if (p.allFinite())
    {
      low = std::min(low, p.z());
      high = std::max(high, p.z());
    }
  }
  vtkNew<vtkCellArray> triangles;
  const auto id = [&g](int r, int c) { return static_cast<vtkIdType>(r) * g.columns + c; };
  const auto ok = [&g](vtkIdType k) { return g.enu[static_cast<std::size_t>(k)].allFinite(); };
  for (int r = 0; r + 1 < g.rows; ++r)
  {
    for (int c = 0; c + 1 < g.columns; ++c)
    {
      const vtkIdType a = id(r, c);
      const vtkIdType b = id(r, c + 1);
      const vtkIdType d = id(r + 1, c);
      const vtkIdType e = id(r + 1, c + 1);
      if (ok(a) && ok(b) && ok(e))
      {
        const vtkIdType t[3] = {a, b, e};
        triangles->InsertNextCell(3, t);
      }
      if (ok(a) && ok(e) && ok(d))
      {
        const vtkIdType t[3] = {a, e, d};
        triangles->InsertNextCell(3, t);
      }
    }
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(triangles);
  const bool textured = !g.rgb.empty() && !g.texture.empty();
  if (textured)
  {
    vtkNew<vtkFloatArray> tc;
    tc->SetNumberOfComponents(2);
    tc->SetNumberOfTuples(static_cast<vtkIdType>(n));
    for (std::size_t i = 0; i < n; ++i)
    {
      tc->SetTuple2(static_cast<vtkIdType>(i), g.texture[i][0], g.texture[i][1]);
    }
    poly->GetPointData()->SetTCoords(tc);
  }
  else
  {
    // No image: green low to tan high, so relief reads at a glance.
    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetNumberOfComponents(3);
    colours->SetName("height");
    colours->SetNumberOfTuples(static_cast<vtkIdType>(n));
    const double span = std::max(1.0, high - low);
    for (std::size_t i = 0; i < n; ++i)
    {
      const double t = std::isfinite(g.enu[i].z()) ? std::clamp((g.enu[i].z() - low) / span, 0.0, 1.0) : 0.0;
      const auto mix = [t](double a, double b) { return static_cast<unsigned char>(std::lround(255 * (a + (b - a) * t))); };
      colours->SetTuple3(static_cast<vtkIdType>(i), mix(0.32, 0.80), mix(0.55, 0.70), mix(0.30, 0.50));
    }
    poly->GetPointData()->SetScalars(colours);
  }
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(poly);
  normals->SplittingOff();
  normals->ConsistencyOn();
  normals->ComputePointNormalsOn();
  normals->Update();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(normals->GetOutputPort());
  mapper->SetScalarVisibility(!textured);
  ground_actor_ = vtkSmartPointer<vtkActor>::New();
  ground_actor_->SetMapper(mapper);
  ground_actor_->GetProperty()->SetAmbient(0.45);
  ground_actor_->GetProperty()->SetDiffuse(0.6);
  ground_actor_->GetProperty()->SetSpecular(0.0);
  ground_actor_->PickableOff();
  if (textured)
  {
    vtkNew<vtkImageData> image;
    image->SetDimensions(g.image_width, g.image_height, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    std::memcpy(image->GetScalarPointer(), g.rgb.data(), g.rgb.size());
    vtkNew<vtkTexture> texture;
    texture->SetInputData(image);
    texture->InterpolateOn();
    texture->MipmapOn();
    texture->RepeatOff();
    texture->EdgeClampOn();
    ground_actor_->SetTexture(texture);
    ground_actor_->GetProperty()->SetColor(1, 1, 1);
  }
  renderer_->AddActor(ground_actor_);
  // The grid lies on the lowest ground, so it does not cut through the relief.
  if (std::isfinite(low))
  {
    ground_ = std::min(ground_, low);
  }
}

void SceneView::refresh_blocked_sight()
{
  blocked_at_.assign(data_.targets.size(), std::nullopt);
  if (!data_.ground || !data_.ground->heights)
  {
    return;
  }
  if (!blocked_actor_)
  {
    blocked_poly_ = vtkSmartPointer<vtkPolyData>::New();
    blocked_actor_ = make_actor(blocked_poly_);
    set_colour(blocked_actor_->GetProperty(), palette::blocked);
    blocked_actor_->GetProperty()->SetLineWidth(3);
    blocked_actor_->GetProperty()->LightingOff();
    blocked_actor_->PickableOff();
    blocked_actor_->SetVisibility(options_.lines_of_sight);
    renderer_->AddActor(blocked_actor_);
  }
  const HeightGrid& heights = *data_.ground->heights;
  // Dashes of a fixed length in metres: long enough to read from the whole survey's view.
  const double dash = std::max(1.0, std::max(bounds_[1] - bounds_[0], bounds_[3] - bounds_[2]) / 150);
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  for (std::size_t i = 0; i < data_.targets.size(); ++i)
  {
    const std::size_t s = data_.targets[i].station;
    if (s >= station_enu_.size() || (!glyphs_ && !selected_[i]))
    {
      continue; // as the lines of sight themselves (refresh_targets)
    }
    const Vector3& from = station_enu_[s];
    const Vector3& to = target_enu_[i];
    const std::vector<Obstruction> below = terrain_obstructions(heights, from, to);
    if (below.empty())
    {
      continue;
    }
    blocked_at_[i] = below.front().from;
    const Vector3 along = (to - from).normalized();
    // Under the ground the stretch would be hidden: it is drawn on the surface above it, each dash
    // as a polyline that follows the ground.
    const double step = 0.5 * std::min(heights.dx, heights.dy);
    for (const Obstruction& o : below)
    {
      for (double a = o.from; a < o.to; a += 2 * dash)
      {
        const double b = std::min(o.to, a + dash);
        const int pieces = std::max(1, static_cast<int>(std::ceil((b - a) / step)));
        std::vector<vtkIdType> ids;
        for (int k = 0; k <= pieces; ++k)
        {
          const Vector3 p = from + along * (a + (b - a) * k / pieces);
          const double ground = heights.height_at(p.x(), p.y());
          ids.push_back(points->InsertNextPoint(p.x(), p.y(), std::isfinite(ground) ? std::max(p.z(), ground + 0.3) : p.z()));
        }
        lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      }
    }
  }
  blocked_poly_->SetPoints(points);
  blocked_poly_->SetLines(lines);
  blocked_poly_->Modified();
  const bool any = std::any_of(blocked_at_.begin(), blocked_at_.end(), [](const auto& b) { return b.has_value(); });
  if (legend_ && any != legend_blocked_ && options_.lines_of_sight)
  {
    build_legend(); // it lists what is drawn
  }
}

std::optional<double> SceneView::sight_blocked_at(std::size_t i) const
{
  return i < blocked_at_.size() ? blocked_at_[i] : std::nullopt;
}

} // namespace tnav::viz::detail
