#pragma once
/// @file
/// A height model on a regular grid in a local East-North-Up frame, and where a straight line of
/// sight passes below it: the one test the scene draws and every text output prints.

#include <tnav/core/types.hpp>

#include <vector>

namespace tnav
{

/// Heights ("up", metres) of the ground at the nodes of a regular grid in a local ENU frame:
/// node (row, column) is at east = west + column * dx, north = south + row * dy.
struct HeightGrid
{
  double west = 0;  ///< easting of column 0 (metres)
  double south = 0; ///< northing of row 0 (metres)
  double dx = 1;    ///< spacing of the columns (metres, > 0)
  double dy = 1;    ///< spacing of the rows (metres, > 0)
  int columns = 0;
  int rows = 0;
  /// columns * rows heights, row-major from the south-west node: [row * columns + column]; NaN
  /// where the model has no data.
  std::vector<double> up;

  /// The ground's height at (east, north): bilinear between the four nodes around it; NaN outside
  /// the grid or when one of them has no data.
  [[nodiscard]] double height_at(double east, double north) const;
};

/// A stretch of a line of sight below the ground, in metres along the line from its start.
struct Obstruction
{
  double from = 0;
  double to = 0;
};

/// The stretches of the straight line from `start` to `end` (ENU metres) where it runs more than
/// `margin` metres below the ground of `grid`. The line is sampled at `step` metres (0: a quarter
/// of the grid's smaller spacing), and each stretch's ends are where the line's height above the
/// ground crosses -margin, interpolated linearly between samples. Where the ground has no height
/// the line is not below it. Empty when the line clears the ground everywhere.
[[nodiscard]] std::vector<Obstruction> terrain_obstructions(
  const HeightGrid& grid, const Vector3& start, const Vector3& end, double margin = 0.5, double step = 0);

} // namespace tnav
