// SceneView's actors of the scene (scene_view_parts.hpp): observers, reference points, targets,
// the selection halo, lines of sight, error ellipsoids, labels and the measurement line.
#include "scene_view_parts.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkConeSource.h>
#include <vtkCubeSource.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkIntArray.h>
#include <vtkLabelPlacementMapper.h>
#include <vtkPointData.h>
#include <vtkPointSetToLabelHierarchy.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkStringArray.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

namespace tnav::viz::detail
{
namespace
{

// sqrt of the 90 % quantile of chi-square with 3 degrees of freedom (6.25139).
constexpr double kP90Scale3d = 2.50028;

std::array<unsigned char, 3> bytes(Colour c)
{
  auto b = [](double v) { return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return {b(c.r), b(c.g), b(c.b)};
}

} // namespace

void SceneView::build_observers()
{
  if (station_enu_.empty())
  {
    return;
  }
  vtkNew<vtkPoints> points;
  vtkNew<vtkDoubleArray> direction;
  direction->SetName("direction");
  direction->SetNumberOfComponents(3);
  for (std::size_t i = 0; i < station_enu_.size(); ++i)
  {
    const Vector3& p = station_enu_[i];
    points->InsertNextPoint(p.x(), p.y(), p.z());
    const double h = data_.observers[i].heading * std::numbers::pi / 180;
    direction->InsertNextTuple3(std::sin(h), std::cos(h), 0);
  }
  observer_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkPolyData* poly = observer_poly_;
  poly->SetPoints(points);
  poly->GetPointData()->AddArray(direction);
  // Sized in pixels: a unit cone scaled each frame (update_glyph_scales).
  vtkNew<vtkConeSource> cone;
  cone->SetHeight(1);
  cone->SetRadius(0.37);
  cone->SetResolution(24);
  cone->SetCenter(0.25, 0, 0); // the apex ahead of the station, the base around it
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetSourceConnection(cone->GetOutputPort());
  mapper->SetOrientationArray("direction");
  mapper->SetOrientationModeToDirection();
  mapper->SetScaleArray("scale");
  mapper->SetScaleModeToScaleByMagnitude();
  mapper->ScalingOn();
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  update_glyph_scales();
  set_colour(actor->GetProperty(), palette::observer);
  actor->PickableOff();
  renderer_->AddActor(actor);

  if (several_sessions())
  {
    // Each session's stations in its colour, and its own path between them.
    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetName("colour");
    colours->SetNumberOfComponents(3);
    for (const ObserverStation& s : data_.observers)
    {
      const auto c = bytes(colour_of_session(s.session));
      colours->InsertNextTypedTuple(c.data());
    }
    poly->GetPointData()->SetScalars(colours);
    mapper->ScalarVisibilityOn();
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    for (std::size_t k = 0; k < data_.sessions.size(); ++k)
    {
      vtkNew<vtkCellArray> line;
      std::vector<vtkIdType> ids;
      for (std::size_t i = 0; i < station_enu_.size(); ++i)
      {
        if (data_.observers[i].session == k)
        {
          ids.push_back(static_cast<vtkIdType>(i));
        }
      }
      if (ids.size() < 2)
      {
        continue;
      }
      line->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      vtkNew<vtkPolyData> path;
      path->SetPoints(points);
      path->SetLines(line);
      auto path_actor = make_actor(path);
      set_colour(path_actor->GetProperty(), colour_of_session(k));
      path_actor->GetProperty()->SetLineWidth(2);
      path_actor->GetProperty()->SetOpacity(0.6);
      path_actor->PickableOff();
      renderer_->AddActor(path_actor);
    }
    return;
  }

  if (station_enu_.size() > 1)
  {
    vtkNew<vtkPolyData> path;
    path->SetPoints(points);
    vtkNew<vtkCellArray> line;
    line->InsertNextCell(static_cast<int>(station_enu_.size()));
    for (std::size_t i = 0; i < station_enu_.size(); ++i)
    {
      line->InsertCellPoint(static_cast<vtkIdType>(i));
    }
    path->SetLines(line);
    auto path_actor = make_actor(path);
    set_colour(path_actor->GetProperty(), palette::observer);
    path_actor->GetProperty()->SetLineWidth(2);
    path_actor->GetProperty()->SetOpacity(0.6);
    path_actor->PickableOff();
    renderer_->AddActor(path_actor);
  }
}

void SceneView::build_references()
{
  if (reference_enu_.empty())
  {
    return;
  }
  vtkNew<vtkPoints> points;
  for (const Vector3& p : reference_enu_)
  {
    points->InsertNextPoint(p.x(), p.y(), p.z());
  }
  reference_poly_ = vtkSmartPointer<vtkPolyData>::New();
  reference_poly_->SetPoints(points);
  vtkNew<vtkCubeSource> cube; // a unit cube, scaled to pixels each frame
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(reference_poly_);
  mapper->SetSourceConnection(cube->GetOutputPort());
  mapper->SetScaleArray("scale");
  mapper->SetScaleModeToScaleByMagnitude();
  mapper->ScalingOn();
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  update_glyph_scales();
  set_colour(actor->GetProperty(), palette::reference);
  actor->PickableOff();
  renderer_->AddActor(actor);
}

void SceneView::build_targets()
{
  glyphs_ = data_.targets.size() <= kGlyphTargetLimit;

  targets_poly_ = vtkSmartPointer<vtkPolyData>::New();
  targets_poly_->SetPoints(vtkNew<vtkPoints>());
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("colour");
  colours->SetNumberOfComponents(3);
  targets_poly_->GetPointData()->SetScalars(colours);
  targets_actor_ = vtkSmartPointer<vtkActor>::New();
  if (glyphs_)
  {
    vtkNew<vtkSphereSource> sphere; // a unit sphere, scaled to kTargetRadiusPx each frame
    sphere->SetRadius(1);
    sphere->SetThetaResolution(20);
    sphere->SetPhiResolution(14);
    vtkNew<vtkGlyph3DMapper> mapper;
    mapper->SetInputData(targets_poly_);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->SetScaleArray("scale");
    mapper->SetScaleModeToScaleByMagnitude();
    mapper->ScalingOn();
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    targets_actor_->SetMapper(mapper);
  }
  else
  {
    targets_poly_->SetVerts(vtkNew<vtkCellArray>());
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(targets_poly_);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    targets_actor_->SetMapper(mapper);
    targets_actor_->GetProperty()->SetPointSize(3);
    targets_actor_->GetProperty()->LightingOff();
  }
  renderer_->AddActor(targets_actor_);

  // The selection halo: larger translucent spheres around the selected targets.
  halo_poly_ = vtkSmartPointer<vtkPolyData>::New();
  halo_poly_->SetPoints(vtkNew<vtkPoints>());
  {
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(1);
    sphere->SetThetaResolution(24);
    sphere->SetPhiResolution(16);
    vtkNew<vtkGlyph3DMapper> mapper;
    mapper->SetInputData(halo_poly_);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->SetScaleArray("scale");
    mapper->SetScaleModeToScaleByMagnitude();
    mapper->ScalingOn();
    mapper->ScalarVisibilityOff();
    halo_actor_ = vtkSmartPointer<vtkActor>::New();
    halo_actor_->SetMapper(mapper);
    set_colour(halo_actor_->GetProperty(), palette::selected);
    halo_actor_->GetProperty()->SetOpacity(0.35);
    halo_actor_->PickableOff();
    renderer_->AddActor(halo_actor_);
  }

  sight_poly_ = vtkSmartPointer<vtkPolyData>::New();
  sight_actor_ = make_actor(sight_poly_);
  set_colour(sight_actor_->GetProperty(), palette::sight);
  if (several_sessions())
  {
    auto* smapper = vtkPolyDataMapper::SafeDownCast(sight_actor_->GetMapper());
    smapper->SetColorModeToDirectScalars();
    smapper->SetScalarModeToUseCellData();
  }
  sight_actor_->GetProperty()->SetOpacity(0.45);
  sight_actor_->GetProperty()->LightingOff();
  sight_actor_->PickableOff();
  renderer_->AddActor(sight_actor_);

  ellipsoid_poly_ = vtkSmartPointer<vtkPolyData>::New();
  ellipsoid_actor_ = make_actor(ellipsoid_poly_);
  auto* emapper = vtkPolyDataMapper::SafeDownCast(ellipsoid_actor_->GetMapper());
  emapper->SetColorModeToDirectScalars();
  emapper->SetScalarModeToUsePointData();
  ellipsoid_actor_->GetProperty()->SetOpacity(0.35);
  ellipsoid_actor_->GetProperty()->BackfaceCullingOn();
  ellipsoid_actor_->PickableOff();
  renderer_->AddActor(ellipsoid_actor_);

  // CE90 discs on the ground under the targets (with the ellipsoids): a translucent fill and its
  // rim, drawn over the ground and the grid they lie on.
  disc_poly_ = vtkSmartPointer<vtkPolyData>::New();
  disc_actor_ = make_actor(disc_poly_);
  rim_poly_ = vtkSmartPointer<vtkPolyData>::New();
  rim_actor_ = make_actor(rim_poly_);
  for (vtkActor* a : {disc_actor_.Get(), rim_actor_.Get()})
  {
    auto* m = vtkPolyDataMapper::SafeDownCast(a->GetMapper());
    m->SetColorModeToDirectScalars();
    m->SetScalarModeToUsePointData();
    m->SetRelativeCoincidentTopologyPolygonOffsetParameters(-2, -4);
    m->SetRelativeCoincidentTopologyLineOffsetParameters(-2, -6);
    a->GetProperty()->LightingOff();
    a->PickableOff();
    renderer_->AddActor(a);
  }
  disc_actor_->GetProperty()->SetOpacity(0.28);
  rim_actor_->GetProperty()->SetOpacity(0.9);
  rim_actor_->GetProperty()->SetLineWidth(2);

  measure_poly_ = vtkSmartPointer<vtkPolyData>::New();
  measure_actor_ = make_actor(measure_poly_);
  measure_actor_->GetProperty()->SetColor(1, 1, 1);
  measure_actor_->GetProperty()->SetLineWidth(3);
  measure_actor_->GetProperty()->SetPointSize(7);
  measure_actor_->GetProperty()->LightingOff();
  measure_actor_->PickableOff();
  measure_actor_->VisibilityOff();
  renderer_->AddActor(measure_actor_);

  // Labels of targets and reference points, decluttered by update_labels (a label that would
  // overlap one of higher priority, the balloon or a panel is not drawn: selected > reference >
  // target); the placer draws the ones kept.
  label_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPointSetToLabelHierarchy> hierarchy;
  hierarchy->SetInputData(label_poly_);
  hierarchy->SetLabelArrayName("label");
  hierarchy->SetPriorityArrayName("priority");
  vtkNew<vtkTextProperty> text;
  text->SetFontSize(kLabelFontSize);
  set_colour(text, palette::text);
  text->SetBold(0);
  text->SetShadow(0);
  text->SetJustificationToLeft();
  text->SetVerticalJustificationToBottom();
  hierarchy->SetTextProperty(text);
  vtkNew<vtkLabelPlacementMapper> placer;
  placer->SetInputConnection(hierarchy->GetOutputPort());
  placer->SetShapeToRoundedRect();
  placer->SetStyleToFilled();
  placer->SetBackgroundColor(0.03, 0.04, 0.06);
  placer->SetBackgroundOpacity(0.6);
  placer->SetMargin(kLabelMargin);
  placer->PlaceAllLabelsOn(); // update_labels has decluttered them
  label_actor_ = vtkSmartPointer<vtkActor2D>::New();
  label_actor_->SetMapper(placer);
  label_actor_->PickableOff();
  renderer_->AddActor2D(label_actor_);
}

Colour SceneView::target_colour(std::size_t i) const
{
  if (selected_[i] || data_.targets[i].state == TargetState::selected)
  {
    return palette::selected;
  }
  if (several_sessions())
  {
    return colour_of_session(data_.targets[i].session);
  }
  if (data_.targets[i].state == TargetState::calibrated && !target_raw_[i])
  {
    return palette::calibrated;
  }
  return palette::raw;
}

Colour SceneView::colour_of_session(std::size_t session)
{
  const std::array<double, 3> c = session_colour(session);
  return {c[0], c[1], c[2]};
}

bool SceneView::shown_raw(std::size_t i) const
{
  return target_raw_.at(i);
}

Geodetic SceneView::shown_geodetic(std::size_t i) const
{
  const SceneTarget& t = data_.targets.at(i);
  return target_raw_[i] && t.raw_position ? *t.raw_position : t.position;
}

void SceneView::set_selection(const std::vector<std::size_t>& targets)
{
  selected_.assign(data_.targets.size(), false);
  selection_.clear();
  for (const std::size_t i : targets)
  {
    if (i < data_.targets.size())
    {
      selected_[i] = true;
      selection_.push_back(i);
    }
  }
  refresh_targets();
}

void SceneView::set_measurement_line(std::optional<std::array<Vector3, 2>> ends, bool mark_to)
{
  if (!ends || !(*ends)[0].allFinite() || !(*ends)[1].allFinite())
  {
    measure_actor_->VisibilityOff();
    return;
  }
  vtkNew<vtkPoints> points;
  for (const Vector3& p : *ends)
  {
    points->InsertNextPoint(p.x(), p.y(), p.z());
  }
  vtkNew<vtkCellArray> line;
  const vtkIdType ids[2] = {0, 1};
  line->InsertNextCell(2, ids);
  // A dot where a point picked on the ground is.
  vtkNew<vtkCellArray> dots;
  if (mark_to)
  {
    dots->InsertNextCell(1, &ids[1]);
  }
  measure_poly_->SetPoints(points);
  measure_poly_->SetLines(line);
  measure_poly_->SetVerts(dots);
  measure_poly_->Modified();
  measure_actor_->VisibilityOn();
}

void SceneView::refresh_targets()
{
  const std::size_t n = data_.targets.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const SceneTarget& t = data_.targets[i];
    target_raw_[i] = options_.raw && t.raw_position.has_value();
    target_enu_[i] = frame_.enu(target_raw_[i] ? *t.raw_position : t.position);
  }

  // Points and colours.
  vtkNew<vtkPoints> points;
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("colour");
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vector3& p = target_enu_[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x(), p.y(), p.z());
    const auto c = bytes(target_colour(i));
    colours->SetTypedTuple(static_cast<vtkIdType>(i), c.data());
  }
  targets_poly_->SetPoints(points);
  targets_poly_->GetPointData()->SetScalars(colours);
  if (!glyphs_)
  {
    vtkNew<vtkCellArray> verts;
    verts->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
    for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i)
    {
      verts->InsertNextCell(1, &i);
    }
    targets_poly_->SetVerts(verts);
  }
  targets_poly_->Modified();

  vtkNew<vtkPoints> halo;
  for (const std::size_t i : selection_)
  {
    halo->InsertNextPoint(target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z());
  }
  halo_poly_->SetPoints(halo);
  halo_poly_->Modified();

  // Lines of sight from each target's station.
  {
    vtkNew<vtkPoints> lp;
    vtkNew<vtkCellArray> lines;
    vtkNew<vtkUnsignedCharArray> line_colours; // several sessions: each line in its session's colour
    line_colours->SetName("colour");
    line_colours->SetNumberOfComponents(3);
    for (std::size_t i = 0; i < n; ++i)
    {
      const std::size_t s = data_.targets[i].station;
      if (s >= station_enu_.size() || (!glyphs_ && !selected_[i]))
      {
        continue; // above the glyph limit only the selected targets' lines: 1e5 long translucent
                  // lines cost seconds a frame in software rendering
      }
      const vtkIdType a = lp->InsertNextPoint(station_enu_[s].x(), station_enu_[s].y(), station_enu_[s].z());
      const vtkIdType b = lp->InsertNextPoint(target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z());
      const vtkIdType ids[2] = {a, b};
      lines->InsertNextCell(2, ids);
      if (several_sessions())
      {
        const auto c = bytes(colour_of_session(data_.targets[i].session));
        line_colours->InsertNextTypedTuple(c.data());
      }
    }
    sight_poly_->SetPoints(lp);
    sight_poly_->SetLines(lines);
    if (several_sessions())
    {
      sight_poly_->GetCellData()->SetScalars(line_colours);
    }
    sight_poly_->Modified();
  }
  refresh_blocked_sight();

  refresh_ellipsoids();

  // Labels: every target up to the label limit, the selected ones above it, the reference points.
  // Placed and decluttered each frame (update_labels); here their texts and sizes.
  {
    label_sources_.clear();
    vtkNew<vtkTextRenderer> measure;
    vtkNew<vtkTextProperty> text;
    text->SetFontSize(kLabelFontSize);
    text->SetFontFamilyToArial();
    auto add = [&](const Vector3& p, const std::string& name, int rank, std::optional<std::size_t> target) {
      LabelSource l{p, name, rank, target, 0, 0};
      int bbox[4] = {0, 0, 0, 0};
      if (!name.empty() && measure->GetBoundingBox(text, name, bbox, 72))
      {
        l.w = bbox[1] - bbox[0] + 1 + 2 * kLabelMargin;
        l.h = bbox[3] - bbox[2] + 1 + 2 * kLabelMargin;
      }
      else
      {
        l.w = 8.0 * static_cast<double>(name.size()) + 2 * kLabelMargin;
        l.h = 16 + 2 * kLabelMargin;
      }
      label_sources_.push_back(std::move(l));
    };
    for (std::size_t i = 0; i < reference_enu_.size(); ++i)
    {
      add(reference_enu_[i], data_.references[i].name, 5, std::nullopt);
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      if (n <= kLabelTargetLimit || selected_[i])
      {
        add(target_enu_[i], data_.targets[i].name, selected_[i] ? 10 : 1, i);
      }
    }
  }
  update_glyph_scales();
  refresh_info();
}

// Ellipsoids: a unit sphere mapped through V diag(E k sqrt(lambda)) for every target with a
// covariance (only the selected ones above the glyph limit), all in one polydata; k the 90 % (or
// 1-sigma) scale, E the view's exaggeration (update_exaggeration). Also the median of their
// largest semi-axes unexaggerated, which sets E.
void SceneView::refresh_ellipsoids()
{
  const std::size_t n = data_.targets.size();
  std::vector<double> largest;
  {
    vtkNew<vtkSphereSource> unit;
    unit->SetRadius(1);
    unit->SetThetaResolution(24);
    unit->SetPhiResolution(16);
    unit->Update();
    vtkPolyData* sphere = unit->GetOutput();
    const vtkIdType np = sphere->GetNumberOfPoints();
    const double k = options_.ellipsoid_scale == EllipsoidScale::p90 ? kP90Scale3d : 1.0;
    vtkNew<vtkPoints> ep;
    vtkNew<vtkFloatArray> normals;
    normals->SetNumberOfComponents(3);
    vtkNew<vtkUnsignedCharArray> ecol;
    ecol->SetNumberOfComponents(3);
    vtkNew<vtkCellArray> polys;
    for (std::size_t i = 0; i < n; ++i)
    {
      const auto& cov = data_.targets[i].covariance_enu;
      if (!cov || !cov->allFinite() || (!glyphs_ && !selected_[i]))
      {
        continue;
      }
      const Eigen::SelfAdjointEigenSolver<Matrix3> eig(*cov);
      const Vector3 unexaggerated = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * k;
      largest.push_back(unexaggerated.maxCoeff());
      const Vector3 axes = (unexaggerated * exaggeration_).cwiseMax(1e-4);
      // A proper rotation: with a reflection the sphere's triangles turn inside out (black, culled).
      Matrix3 rotation = eig.eigenvectors();
      if (rotation.determinant() < 0)
      {
        rotation.col(0) *= -1;
      }
      const Matrix3 to_world = rotation * axes.asDiagonal();
      const Matrix3 normal_map = rotation * axes.cwiseInverse().asDiagonal();
      const vtkIdType base = ep->GetNumberOfPoints();
      const auto c = bytes(target_colour(i));
      for (vtkIdType j = 0; j < np; ++j)
      {
        double u[3];
        sphere->GetPoint(j, u);
        const Vector3 uv(u[0], u[1], u[2]);
        const Vector3 p = target_enu_[i] + to_world * uv;
        ep->InsertNextPoint(p.x(), p.y(), p.z());
        const Vector3 nrm = (normal_map * uv).normalized();
        normals->InsertNextTuple3(nrm.x(), nrm.y(), nrm.z());
        ecol->InsertNextTypedTuple(c.data());
      }
      vtkCellArray* cells = sphere->GetPolys();
      const vtkIdType* ids = nullptr;
      vtkIdType count = 0;
      for (cells->InitTraversal(); cells->GetNextCell(count, ids) != 0;)
      {
        polys->InsertNextCell(count);
        for (vtkIdType m = 0; m < count; ++m)
        {
          polys->InsertCellPoint(base + ids[m]);
        }
      }
    }
    ellipsoid_poly_->SetPoints(ep);
    ellipsoid_poly_->SetPolys(polys);
    ellipsoid_poly_->GetPointData()->SetNormals(normals);
    ellipsoid_poly_->GetPointData()->SetScalars(ecol);
    ellipsoid_poly_->Modified();
  }
  refresh_discs();
  if (largest.empty())
  {
    ellipsoid_axis_median_ = 0;
  }
  else
  {
    std::nth_element(largest.begin(), largest.begin() + static_cast<std::ptrdiff_t>(largest.size() / 2), largest.end());
    ellipsoid_axis_median_ = largest[largest.size() / 2];
  }
}

double SceneView::ground_height_at(double east, double north) const
{
  if (data_.ground)
  {
    const SceneGround& g = *data_.ground;
    if (g.heights)
    {
      const double h = g.heights->height_at(east, north);
      if (std::isfinite(h))
      {
        return h;
      }
    }
    else if (g.columns > 1 && g.rows > 1 && g.enu.size() == static_cast<std::size_t>(g.columns) * g.rows)
    {
      // A flat ground (an image without a height model) follows the ellipsoid: the height of its
      // grid point nearest (east, north), found from the grid's corners.
      const Vector3& sw = g.enu.front();
      const Vector3& ne = g.enu.back();
      if (ne.x() > sw.x() && ne.y() > sw.y())
      {
        const auto c = std::lround((east - sw.x()) / (ne.x() - sw.x()) * (g.columns - 1));
        const auto r = std::lround((north - sw.y()) / (ne.y() - sw.y()) * (g.rows - 1));
        if (c >= 0 && c < g.columns && r >= 0 && r < g.rows)
        {
          const double h = g.enu[static_cast<std::size_t>(r * g.columns + c)].z();
          if (std::isfinite(h))
          {
            return h;
          }
        }
      }
    }
  }
  return ground_;
}

void SceneView::refresh_discs()
{
  constexpr int kSides = 48;
  vtkNew<vtkPoints> points;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  vtkNew<vtkCellArray> fills;
  vtkNew<vtkCellArray> rims;
  discs_.clear();
  for (std::size_t i = 0; i < data_.targets.size(); ++i)
  {
    const auto& cov = data_.targets[i].covariance_enu;
    if (!cov || !cov->allFinite() || (!glyphs_ && !selected_[i]))
    {
      continue;
    }
    // The target's CE90 (core target_figures: the figure `targets` prints), exaggerated as the
    // ellipsoids are.
    const double radius = target_figures(*cov).ce90 * exaggeration_;
    if (!(radius > 0) || !std::isfinite(radius))
    {
      continue;
    }
    const Vector3& t = target_enu_[i];
    const double z = ground_height_at(t.x(), t.y());
    discs_.push_back({i, Vector3(t.x(), t.y(), z), radius});
    const auto c = bytes(target_colour(i));
    const vtkIdType centre = points->InsertNextPoint(t.x(), t.y(), z);
    colours->InsertNextTypedTuple(c.data());
    rims->InsertNextCell(kSides + 1);
    for (int k = 0; k < kSides; ++k)
    {
      const double a = 2 * std::numbers::pi * k / kSides;
      points->InsertNextPoint(t.x() + radius * std::cos(a), t.y() + radius * std::sin(a), z);
      colours->InsertNextTypedTuple(c.data());
      rims->InsertCellPoint(centre + 1 + k);
      const vtkIdType tri[3] = {centre, centre + 1 + k, centre + 1 + (k + 1) % kSides};
      fills->InsertNextCell(3, tri);
    }
    rims->InsertCellPoint(centre + 1);
  }
  for (const auto& [poly, cells, lines] :
    {std::tuple{disc_poly_.Get(), fills.Get(), false}, std::tuple{rim_poly_.Get(), rims.Get(), true}})
  {
    poly->SetPoints(points);
    poly->GetPointData()->SetScalars(colours);
    if (lines)
    {
      poly->SetLines(cells);
    }
    else
    {
      poly->SetPolys(cells);
    }
    poly->Modified();
  }
}

} // namespace tnav::viz::detail
