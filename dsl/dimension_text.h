// How each physical dimension reads, in one table (dsl/mission_model.cc) that the checker's
// messages, DimensionPhrase, the DOT export and the trial database's units all use.
#pragma once

#include "dsl/mission_model.h"

namespace sortie::dsl {

struct DimensionText {
  const char* phrase;         // "a length", for messages
  const char* written_units;  // the units mission text may use: "m, cm, mm"
  const char* si_unit;        // the stored SI unit: "m", "s", "Hz", "ratio", "rad", "m/s", "rad/s"
  const char* display_unit;   // the unit values are shown in: as si_unit, but "%" for ratios
  double display_scale;       // SI value * display_scale = shown value (100 for ratios)
};

const DimensionText& TextOf(Dimension dimension);

}  // namespace sortie::dsl
