// The Orocos KDL chain of one arm of a coop model, from the same parameters: a fixed segment placing link
// frame 0 in tau_b, seven RotZ segments with Frame::DH (standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha)), whose
// tip frame is link frame i, so KDL's tip-frame inertia is the link inertia as given (COM in link frame i),
// and a fixed segment to the TCP carrying the payload (given in the TCP frame = that segment's tip frame).
// Shared by the model's KDL cross-check, the KDL reference of the control tick and the benchmarks.
#pragma once

#include <kdl/chain.hpp>
#include <string>

#include "coop/model/arm_model.hpp"

namespace coop::kdl {

inline KDL::Frame to_kdl(const Pose& X) {
  return KDL::Frame(KDL::Rotation(X.R(0, 0), X.R(0, 1), X.R(0, 2), X.R(1, 0), X.R(1, 1), X.R(1, 2), X.R(2, 0),
                                  X.R(2, 1), X.R(2, 2)),
                    KDL::Vector(X.p.x(), X.p.y(), X.p.z()));
}

inline KDL::RigidBodyInertia to_kdl(const RigidBodyInertia& b) {
  const Mat3& I = b.inertia_com;
  return KDL::RigidBodyInertia(b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
                               KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

inline KDL::Chain chain(const ArmModel& m) {
  KDL::Chain c;
  c.addSegment(KDL::Segment("base", KDL::Joint(KDL::Joint::None), to_kdl(m.base_b)));
  for (std::size_t i = 0; i < ArmModel::kJoints; ++i) {
    const DhJoint& j = m.dh[i];
    c.addSegment(KDL::Segment("link" + std::to_string(i + 1), KDL::Joint(KDL::Joint::RotZ),
                              KDL::Frame::DH(j.a, j.alpha, j.d, j.theta_offset), to_kdl(m.link[i])));
  }
  c.addSegment(KDL::Segment("tcp", KDL::Joint(KDL::Joint::None), to_kdl(m.link7_to_tcp), to_kdl(m.payload)));
  return c;
}

}  // namespace coop::kdl
