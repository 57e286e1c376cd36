// The interface every reference generator offers the trajectory tracker: a ReferencePoint at a
// time since the reference started. Implementations: PolynomialReference (§6.3.3),
// PokeReference (§6.3.4), WaypointSequence; VisualServoing produces PolynomialReferences.
#pragma once

#include "controllers/types.h"

namespace sortie::controllers {

class ReferenceTrajectory {
 public:
  virtual ~ReferenceTrajectory() = default;

  // t in s since the start of the reference. Before 0 the start is returned; after Duration()
  // the end. Yaw is continuous (not wrapped); the controller wraps the yaw error.
  virtual ReferencePoint Evaluate(double t) const = 0;

  // s; +infinity for a reference that never ends on its own (e.g. poking).
  virtual double Duration() const = 0;

  bool Finished(double t) const { return t >= Duration(); }
};

}  // namespace sortie::controllers
