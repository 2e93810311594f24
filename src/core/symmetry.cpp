#include "neurodyn/core/symmetry.h"

#include <cmath>
#include <string>

#include "neurodyn/core/error.h"

namespace neurodyn {

void checkSymmetryOrder(int order) {
  if (order < 0 || order > kMaxSymmetryOrder)
    throw Error("symmetry order " + std::to_string(order) + " outside 0.." +
                std::to_string(kMaxSymmetryOrder) + " (0: any angle, 1: none, n: alike every 360/n deg)");
}

double nearestEquivalentAngle(double angle_deg, double reference_deg, int order) {
  checkSymmetryOrder(order);
  if (order == 0) return reference_deg;
  const double period = 360.0 / order;
  // The offset from the reference reduced to (-period / 2, period / 2].
  double d = std::fmod(angle_deg - reference_deg, period);
  if (d > period / 2) d -= period;
  if (d <= -period / 2) d += period;
  return reference_deg + d;
}

double symmetricAngleError(double a_deg, double b_deg, int order) {
  return std::abs(nearestEquivalentAngle(a_deg, b_deg, order) - b_deg);
}

}  // namespace neurodyn
