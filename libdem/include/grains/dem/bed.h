// The bed's void ratio: of a packing settled under gravity (along -z) in a container, the
// void ratio of the part below its free surface, beside the container's own (World::void_ratio,
// which counts the empty space above the bed too). Definitions: docs/output.md ("series.csv").
#pragma once

#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

class World;

struct BedMeasure {
  double floor = 0;       // z of the container's floor (the box's z- wall, else domain min)
  double surface = 0;     // z of the free surface
  double void_ratio = 0;  // below the surface: A (surface - floor) / solid below - 1 (0: no bed)
  int columns = 0;        // columns the surface was taken over
};

// The free surface is the median, over square columns of about two mean equivalent diameters
// across the container's floor (at least one), of each column's highest grain top (the exact
// highest point of the grains whose mass centres lie in it; an empty column counts as the
// floor): a grain perched on the bed or still in flight moves one column, and the median
// ignores any minority of columns. Grains count towards the solid below it with the part of
// their volume-equivalent sphere (about the mass centre) below it.
BedMeasure bed_measure(const World& w);

}  // namespace grains::dem
