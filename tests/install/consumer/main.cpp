// Uses the installed headers and library: a rotation round trip and a status text.
#include <cmath>
#include <cstdio>

#include "coop/config.hpp"
#include "coop/math/quaternion.hpp"
#include "coop/status.hpp"

int main() {
  const coop::Vec3 r(0.1, -0.2, 0.3);
  const coop::Vec3 back = coop::rotation_vector(coop::quat_from_rotation_vector(r));
  const double err = (back - r).norm();
  std::printf("coop consumer: %zu joints, rotation round trip error %.2e, status '%s'\n", coop::config::kJoints,
              err, coop::to_string(coop::Status::kOk));
  return err < 1e-12 ? 0 : 1;
}
