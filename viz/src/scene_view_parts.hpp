#pragma once
/// @file
/// What the files defining SceneView share (internal to them; see scene_view.hpp for the class).
/// SceneView is one class whose members are defined along the scene's seams:
/// - scene_view.cpp: construction, the frame and extent, the options; SceneData and ViewPreset
/// - scene_actors.cpp: observers, reference points, targets, selection halo, lines of sight,
///   error ellipsoids, labels, the measurement line
/// - scene_tracks.cpp: the tracks and their playback
/// - scene_overlays.cpp: grid and its labels, axes, north arrow, scale bar, info, legend, balloon;
///   per frame: the glyphs' pixel sizes, the balloon's place, the label declutter
/// - scene_camera.cpp: the view presets, display coordinates, picking, and navigation (zoom to a
///   display point, centre on a point, the turntable orbit with its limits)

#include "scene_view.hpp"

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>

namespace tnav::viz::detail
{

inline void set_colour(vtkProperty* p, Colour c)
{
  p->SetColor(c.r, c.g, c.b);
}

inline void set_colour(vtkTextProperty* p, Colour c)
{
  p->SetColor(c.r, c.g, c.b);
}

/// An actor drawing `poly` through a vtkPolyDataMapper.
inline vtkSmartPointer<vtkActor> make_actor(vtkPolyData* poly)
{
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

} // namespace tnav::viz::detail
