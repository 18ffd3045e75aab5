// The ground under the survey: the SceneGround grid as triangles, in tiles each drawn at the level
// of detail the camera's distance asks for, draped with its image or, with none, shaded by height;
// and the stretches of the lines of sight below it, dashed red
// (scene_view.hpp).

#include "scene_view.hpp"
#include "scene_view_parts.hpp"

#include <tnav/core/terrain.hpp>

#include <Eigen/Geometry>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLegendBoxActor.h>
#include <vtkMath.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

namespace tnav::viz::detail
{

namespace
{

// The ground's tiles: at most this many a side, each at least kTileMin cells a side (a power of 2,
// so that its levels halve it down to one cell).
constexpr int kTilesASide = 8;
constexpr int kTileMin = 32;

// The indices of one level along a tile's side: every `stride`-th from `first`, and `last`.
std::vector<int> samples(int first, int last, int stride)
{
  std::vector<int> out;
  for (int k = first; k < last; k += stride)
  {
    out.push_back(k);
  }
  out.push_back(last);
  return out;
}

} // namespace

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
  const auto at = [&g](int r, int c) -> const Vector3& {
    return g.enu[static_cast<std::size_t>(r) * static_cast<std::size_t>(g.columns) + static_cast<std::size_t>(c)];
  };
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (const Vector3& p : g.enu)
  {
    if (p.allFinite())
    {
      low = std::min(low, p.z());
      high = std::max(high, p.z());
    }
  }
  // Each point's normal on the full grid: the mean of its triangles' unit normals, so that the
  // tiles, whatever their level, are lit alike along their shared edges.
  std::vector<Vector3> normal(n, Vector3::Zero());
  for (int r = 0; r + 1 < g.rows; ++r)
  {
    for (int c = 0; c + 1 < g.columns; ++c)
    {
      const Vector3& a = at(r, c);
      const Vector3& b = at(r, c + 1);
      const Vector3& d = at(r + 1, c);
      const Vector3& e = at(r + 1, c + 1);
      const auto add = [&](const Vector3& p, const Vector3& q, const Vector3& t, int rp, int cp, int rq, int cq, int rt, int ct) {
        if (!p.allFinite() || !q.allFinite() || !t.allFinite())
        {
          return;
        }
        const Vector3 m = (q - p).cross(t - p);
        if (m.norm() == 0)
        {
          return;
        }
        const Vector3 u = m.normalized();
        for (const auto& [rr, cc] : {std::pair{rp, cp}, std::pair{rq, cq}, std::pair{rt, ct}})
        {
          normal[static_cast<std::size_t>(rr) * static_cast<std::size_t>(g.columns) + static_cast<std::size_t>(cc)] += u;
        }
      };
      add(a, b, e, r, c, r, c + 1, r + 1, c + 1);
      add(a, e, d, r, c, r + 1, c + 1, r + 1, c);
    }
  }
  for (Vector3& m : normal)
  {
    m = m.norm() > 0 ? m.normalized() : Vector3::UnitZ();
  }
  const bool textured = !g.rgb.empty() && !g.texture.empty();
  const double span = std::max(1.0, high - low);
  vtkSmartPointer<vtkTexture> texture;
  if (textured)
  {
    vtkNew<vtkImageData> image;
    image->SetDimensions(g.image_width, g.image_height, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    std::memcpy(image->GetScalarPointer(), g.rgb.data(), g.rgb.size());
    texture = vtkSmartPointer<vtkTexture>::New();
    texture->SetInputData(image);
    texture->InterpolateOn();
    texture->MipmapOn();
    // Trilinear, not anisotropic: llvmpipe's anisotropic filtering (VTK asks for 4x) doubled a
    // frame's time over the image.
    texture->SetMaximumAnisotropicFiltering(1);
    texture->RepeatOff();
    texture->EdgeClampOn();
  }

  // The tiles and their levels: level k takes every 2^k-th point of the full grid (and the tile's
  // last), down to one cell. A tile with a point without ground keeps the full grid.
  int tile = kTileMin;
  while (tile * kTilesASide < std::max(g.columns, g.rows) - 1)
  {
    tile *= 2;
  }
  int levels = 1;
  while ((1 << (levels - 1)) < tile)
  {
    ++levels;
  }
  const int tiles_x = (g.columns - 2) / tile + 1;
  const int tiles_y = (g.rows - 2) / tile + 1;
  struct Span
  {
    int r0, r1, c0, c1;
    bool complete = true;
  };
  std::vector<Span> spans;
  for (int ty = 0; ty < tiles_y; ++ty)
  {
    for (int tx = 0; tx < tiles_x; ++tx)
    {
      Span s{ty * tile, std::min(g.rows - 1, (ty + 1) * tile), tx * tile, std::min(g.columns - 1, (tx + 1) * tile)};
      for (int r = s.r0; r <= s.r1 && s.complete; ++r)
      {
        for (int c = s.c0; c <= s.c1 && s.complete; ++c)
        {
          s.complete = at(r, c).allFinite();
        }
      }
      spans.push_back(s);
    }
  }
  // Each level's largest departure from the full grid: over the full grid's points of each of its
  // cells, the distance to the level's triangle above or below them.
  std::vector<std::vector<double>> errors(spans.size(), std::vector<double>(static_cast<std::size_t>(levels), 0.0));
  double deepest = 0;
  for (std::size_t t = 0; t < spans.size(); ++t)
  {
    const Span& s = spans[t];
    for (int k = 1; k < levels; ++k)
    {
      if (!s.complete)
      {
        errors[t][static_cast<std::size_t>(k)] = std::numeric_limits<double>::infinity();
        continue;
      }
      const std::vector<int> rs = samples(s.r0, s.r1, 1 << k);
      const std::vector<int> cs = samples(s.c0, s.c1, 1 << k);
      double worst = 0;
      for (std::size_t i = 0; i + 1 < rs.size(); ++i)
      {
        for (std::size_t j = 0; j + 1 < cs.size(); ++j)
        {
          const Vector3& a = at(rs[i], cs[j]);
          const Vector3& b = at(rs[i], cs[j + 1]);
          const Vector3& d = at(rs[i + 1], cs[j]);
          const Vector3& e = at(rs[i + 1], cs[j + 1]);
          for (int r = rs[i]; r <= rs[i + 1]; ++r)
          {
            for (int c = cs[j]; c <= cs[j + 1]; ++c)
            {
              const double v = static_cast<double>(r - rs[i]) / (rs[i + 1] - rs[i]);
              const double u = static_cast<double>(c - cs[j]) / (cs[j + 1] - cs[j]);
              // The cell's triangles as drawn: (a, b, e) where u >= v, else (a, e, d).
              const Vector3 p = u >= v ? Vector3(a + u * (b - a) + v * (e - b)) : Vector3(a + v * (d - a) + u * (e - d));
              worst = std::max(worst, (at(r, c) - p).norm());
            }
          }
        }
      }
      errors[t][static_cast<std::size_t>(k)] = worst;
      deepest = std::max(deepest, worst);
    }
  }
  // Skirts: along a tile's edges inside the ground, a wall hanging below the edge, deeper than any
  // level departs from the full grid, so that two tiles of different levels leave no crack between
  // them. Under the surface, it is hidden.
  const double skirt = deepest + 0.01 * span + 0.1;
  for (std::size_t t = 0; t < spans.size(); ++t)
  {
    const Span& s = spans[t];
    GroundTile out;
    out.error = errors[t];
    out.bounds = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int r = s.r0; r <= s.r1; ++r)
    {
      for (int c = s.c0; c <= s.c1; ++c)
      {
        const Vector3& p = at(r, c);
        if (p.allFinite())
        {
          for (int a = 0; a < 3; ++a)
          {
            out.bounds[static_cast<std::size_t>(2 * a)] = std::min(out.bounds[static_cast<std::size_t>(2 * a)], p[a]);
            out.bounds[static_cast<std::size_t>(2 * a + 1)] = std::max(out.bounds[static_cast<std::size_t>(2 * a + 1)], p[a]);
          }
        }
      }
    }
    for (int k = 0; k < levels; ++k)
    {
      if (!std::isfinite(out.error[static_cast<std::size_t>(k)]))
      {
        break;
      }
      const std::vector<int> rs = samples(s.r0, s.r1, 1 << k);
      const std::vector<int> cs = samples(s.c0, s.c1, 1 << k);
      vtkNew<vtkPoints> points;
      points->SetDataTypeToDouble();
      vtkNew<vtkFloatArray> normals;
      normals->SetNumberOfComponents(3);
      vtkNew<vtkFloatArray> tc;
      tc->SetNumberOfComponents(2);
      vtkNew<vtkUnsignedCharArray> colours;
      colours->SetNumberOfComponents(3);
      colours->SetName("height");
      // A point of the full grid, lowered by `below` (a skirt's foot).
      const auto add = [&](int r, int c, double below) {
        const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(g.columns) + static_cast<std::size_t>(c);
        const Vector3& p = g.enu[i];
        const bool ok = std::isfinite(p.z());
        const vtkIdType id = points->InsertNextPoint(ok ? p.x() : 0.0, ok ? p.y() : 0.0, ok ? p.z() - below : 0.0);
        normals->InsertNextTuple3(normal[i].x(), normal[i].y(), normal[i].z());
        if (textured)
        {
          tc->InsertNextTuple2(g.texture[i][0], g.texture[i][1]);
        }
        else
        {
          // No image: green low to tan high, so relief reads at a glance.
          const double h = ok ? std::clamp((p.z() - low) / span, 0.0, 1.0) : 0.0;
          const auto mix = [h](double from, double to) { return static_cast<double>(std::lround(255 * (from + (to - from) * h))); };
          colours->InsertNextTuple3(mix(0.32, 0.80), mix(0.55, 0.70), mix(0.30, 0.50));
        }
        return id;
      };
      const auto ok = [&](int r, int c) { return at(r, c).allFinite(); };
      for (const int r : rs)
      {
        for (const int c : cs)
        {
          add(r, c, 0);
        }
      }
      const auto id = [&cs](std::size_t i, std::size_t j) { return static_cast<vtkIdType>(i * cs.size() + j); };
      vtkNew<vtkCellArray> triangles;
      for (std::size_t i = 0; i + 1 < rs.size(); ++i)
      {
        for (std::size_t j = 0; j + 1 < cs.size(); ++j)
        {
          const bool a = ok(rs[i], cs[j]);
          const bool b = ok(rs[i], cs[j + 1]);
          const bool d = ok(rs[i + 1], cs[j]);
          const bool e = ok(rs[i + 1], cs[j + 1]);
          if (a && b && e)
          {
            const vtkIdType tri[3] = {id(i, j), id(i, j + 1), id(i + 1, j + 1)};
            triangles->InsertNextCell(3, tri);
          }
          if (a && e && d)
          {
            const vtkIdType tri[3] = {id(i, j), id(i + 1, j + 1), id(i + 1, j)};
            triangles->InsertNextCell(3, tri);
          }
        }
      }
      out.triangles.push_back(static_cast<std::size_t>(triangles->GetNumberOfCells()));
      // The skirts, on the edges another tile shares (not the ground's own border).
      const auto wall = [&](const std::vector<std::pair<int, int>>& edge) {
        for (std::size_t q = 0; q + 1 < edge.size(); ++q)
        {
          const auto [r0, c0] = edge[q];
          const auto [r1, c1] = edge[q + 1];
          if (!ok(r0, c0) || !ok(r1, c1))
          {
            continue;
          }
          const vtkIdType top0 = add(r0, c0, 0);
          const vtkIdType top1 = add(r1, c1, 0);
          const vtkIdType foot0 = add(r0, c0, skirt);
          const vtkIdType foot1 = add(r1, c1, skirt);
          const vtkIdType t0[3] = {top0, foot0, foot1};
          const vtkIdType t1[3] = {top0, foot1, top1};
          triangles->InsertNextCell(3, t0);
          triangles->InsertNextCell(3, t1);
        }
      };
      std::vector<std::pair<int, int>> edge;
      const auto row_edge = [&](int r) {
        edge.clear();
        for (const int c : cs)
        {
          edge.emplace_back(r, c);
        }
        wall(edge);
      };
      const auto column_edge = [&](int c) {
        edge.clear();
        for (const int r : rs)
        {
          edge.emplace_back(r, c);
        }
        wall(edge);
      };
      if (s.r0 > 0)
      {
        row_edge(s.r0);
      }
      if (s.r1 < g.rows - 1)
      {
        row_edge(s.r1);
      }
      if (s.c0 > 0)
      {
        column_edge(s.c0);
      }
      if (s.c1 < g.columns - 1)
      {
        column_edge(s.c1);
      }
      vtkNew<vtkPolyData> poly;
      poly->SetPoints(points);
      poly->SetPolys(triangles);
      poly->GetPointData()->SetNormals(normals);
      if (textured)
      {
        poly->GetPointData()->SetTCoords(tc);
      }
      else
      {
        poly->GetPointData()->SetScalars(colours);
      }
      auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      mapper->SetInputData(poly);
      mapper->SetScalarVisibility(!textured);
      out.mappers.push_back(mapper);
    }
    ground_full_ += out.triangles.front();
    out.actor = vtkSmartPointer<vtkActor>::New();
    out.actor->SetMapper(out.mappers.front());
    out.actor->GetProperty()->SetAmbient(0.45);
    out.actor->GetProperty()->SetDiffuse(0.6);
    out.actor->GetProperty()->SetSpecular(0.0);
    out.actor->PickableOff();
    if (textured)
    {
      out.actor->SetTexture(texture);
      out.actor->GetProperty()->SetColor(1, 1, 1);
    }
    renderer_->AddActor(out.actor);
    ground_tiles_.push_back(std::move(out));
  }
  // The grid lies on the lowest ground, so it does not cut through the relief.
  if (std::isfinite(low))
  {
    ground_ = std::min(ground_, low);
  }
}

void SceneView::update_ground_detail()
{
  ground_drawn_ = 0;
  if (ground_tiles_.empty())
  {
    return;
  }
  vtkCamera* camera = renderer_->GetActiveCamera();
  const int* size = renderer_->GetSize();
  const double height_px = std::max(1, size[1]);
  double eye[3];
  camera->GetPosition(eye);
  double planes[24];
  double aspect = static_cast<double>(std::max(1, size[0])) / height_px;
  camera->GetFrustumPlanes(aspect, planes);
  // Pixels a metre spans at a distance of 1 m (perspective) or anywhere (parallel projection).
  const double px_per_m = camera->GetParallelProjection() != 0
                            ? height_px / (2 * camera->GetParallelScale())
                            : height_px / (2 * std::tan(vtkMath::RadiansFromDegrees(camera->GetViewAngle()) / 2));
  for (GroundTile& t : ground_tiles_)
  {
    const std::array<double, 6>& b = t.bounds;
    double distance = 1;
    if (camera->GetParallelProjection() == 0)
    {
      const double dx = std::max({b[0] - eye[0], 0.0, eye[0] - b[1]});
      const double dy = std::max({b[2] - eye[1], 0.0, eye[1] - b[3]});
      const double dz = std::max({b[4] - eye[2], 0.0, eye[2] - b[5]});
      distance = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    std::size_t level = 0;
    while (ground_tolerance_px_ > 0 && level + 1 < t.mappers.size() &&
           t.error[level + 1] * px_per_m <= ground_tolerance_px_ * distance)
    {
      ++level;
    }
    if (level != t.level)
    {
      t.level = level;
      t.actor->SetMapper(t.mappers[level]);
    }
    // In the view: its box not wholly outside one of the frustum's planes.
    bool inside = true;
    for (int p = 0; p < 6 && inside; ++p)
    {
      const double* q = planes + 4 * p;
      const double x = q[0] >= 0 ? b[1] : b[0];
      const double y = q[1] >= 0 ? b[3] : b[2];
      const double z = q[2] >= 0 ? b[5] : b[4];
      inside = q[0] * x + q[1] * y + q[2] * z + q[3] >= 0;
    }
    if (inside)
    {
      ground_drawn_ += t.triangles[level];
    }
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
