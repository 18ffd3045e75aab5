// SceneView's tracks (scene_view_parts.hpp): the tracks coloured by time and their playback.
#include "scene_view_parts.hpp"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnav::viz::detail
{

void SceneView::build_tracks()
{
  if (data_.tracks.empty())
  {
    return;
  }
  track_t0_ = std::numeric_limits<double>::infinity();
  track_t1_ = -track_t0_;
  for (const SceneTrack& track : data_.tracks)
  {
    std::vector<std::pair<double, Vector3>> fixes;
    for (const TrackPoint& p : track.points)
    {
      track_t0_ = std::min(track_t0_, p.time);
      track_t1_ = std::max(track_t1_, p.time);
      fixes.emplace_back(p.time, frame_.enu(p.position));
      track_times_.push_back(p.time);
    }
    track_enu_.push_back(std::move(fixes));
  }
  std::sort(track_times_.begin(), track_times_.end());
  track_times_.erase(std::unique(track_times_.begin(), track_times_.end()), track_times_.end());

  track_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkLookupTable> lut; // early = violet, late = yellow (a short viridis)
  lut->SetNumberOfTableValues(5);
  lut->SetTableValue(0, 0.267, 0.005, 0.329);
  lut->SetTableValue(1, 0.231, 0.322, 0.545);
  lut->SetTableValue(2, 0.129, 0.569, 0.549);
  lut->SetTableValue(3, 0.369, 0.788, 0.384);
  lut->SetTableValue(4, 0.993, 0.906, 0.144);
  lut->SetTableRange(0, 1);
  lut->Build();
  auto actor = make_actor(track_poly_);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
  if (several_sessions())
  {
    mapper->SetColorModeToDirectScalars(); // each track in its session's colour (set_track_time)
    mapper->SetScalarModeToUseCellData();
  }
  else
  {
    mapper->SetLookupTable(lut);
    mapper->SetScalarRange(0, 1);
    mapper->InterpolateScalarsBeforeMappingOn();
  }
  actor->GetProperty()->SetLineWidth(3);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();
  renderer_->AddActor(actor);

  // Where each moving target is at the playback time (white spheres), hidden until played.
  track_cursor_poly_ = vtkSmartPointer<vtkPolyData>::New();
  track_cursor_poly_->SetPoints(vtkNew<vtkPoints>());
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(marker_ * 1.6);
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(14);
  vtkNew<vtkGlyph3DMapper> cursor_mapper;
  cursor_mapper->SetInputData(track_cursor_poly_);
  cursor_mapper->SetSourceConnection(sphere->GetOutputPort());
  cursor_mapper->ScalingOff();
  cursor_mapper->ScalarVisibilityOff();
  track_cursor_actor_ = vtkSmartPointer<vtkActor>::New();
  track_cursor_actor_->SetMapper(cursor_mapper);
  track_cursor_actor_->GetProperty()->SetColor(1, 1, 1);
  track_cursor_actor_->PickableOff();
  track_cursor_actor_->VisibilityOff();
  renderer_->AddActor(track_cursor_actor_);
  set_track_time(std::nullopt);
}

void SceneView::set_track_time(std::optional<double> time)
{
  if (!track_poly_)
  {
    return;
  }
  track_time_ = time;
  const double span = track_t1_ > track_t0_ ? track_t1_ - track_t0_ : 1.0;
  vtkNew<vtkPoints> points;
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("time");
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkPoints> cursor;
  vtkNew<vtkUnsignedCharArray> track_colours; // several sessions: a cell's colour, its session's
  track_colours->SetName("colour");
  track_colours->SetNumberOfComponents(3);
  for (std::size_t n = 0; n < track_enu_.size(); ++n)
  {
    const auto& fixes = track_enu_[n];
    std::vector<vtkIdType> ids;
    std::optional<Vector3> at;
    for (std::size_t k = 0; k < fixes.size(); ++k)
    {
      const auto& [t, p] = fixes[k];
      if (time && t > *time)
      {
        if (k > 0)
        {
          const auto& [ta, pa] = fixes[k - 1];
          const double f = t > ta ? (*time - ta) / (t - ta) : 0.0;
          at = pa + f * (p - pa);
          ids.push_back(points->InsertNextPoint(at->x(), at->y(), at->z()));
          scalars->InsertNextValue(static_cast<float>((*time - track_t0_) / span));
        }
        break;
      }
      ids.push_back(points->InsertNextPoint(p.x(), p.y(), p.z()));
      scalars->InsertNextValue(static_cast<float>((t - track_t0_) / span));
      at = p;
    }
    if (ids.size() >= 2)
    {
      lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      const Colour c = colour_of_session(data_.tracks[n].session);
      const auto byte = [](double v) { return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
      const unsigned char rgb[3] = {byte(c.r), byte(c.g), byte(c.b)};
      track_colours->InsertNextTypedTuple(rgb);
    }
    if (time && at && *time >= fixes.front().first)
    {
      cursor->InsertNextPoint(at->x(), at->y(), at->z());
    }
  }
  track_poly_->SetPoints(points);
  track_poly_->SetLines(lines);
  track_poly_->GetPointData()->SetScalars(scalars);
  if (several_sessions())
  {
    track_poly_->GetCellData()->SetScalars(track_colours);
  }
  track_poly_->Modified();
  track_cursor_poly_->SetPoints(cursor);
  track_cursor_poly_->Modified();
  track_cursor_actor_->SetVisibility(time.has_value());
}

} // namespace tnav::viz::detail
