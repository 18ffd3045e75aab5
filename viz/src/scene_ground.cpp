// The ground under the survey: the SceneGround grid as triangles, draped with its image or, with
// none, shaded by height (scene_view.hpp).

#include "scene_view.hpp"
#include "scene_view_parts.hpp"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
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

} // namespace tnav::viz::detail
