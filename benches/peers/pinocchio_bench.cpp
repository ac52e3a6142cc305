// Pinocchio's side of the peer benchmark (benches/peers.rs builds and runs this).
//
// Usage: pinocchio_bench LWR4.urdf HAND27.urdf LWR4_SDH2.urdf PALM_FRAME
// First prints one line per case, "<index>\t<criterion name>", then "ready". Then serves batches:
// each input line "<index> <iterations>" runs that case that many times and prints the elapsed
// nanoseconds, so that the caller can alternate Pinocchio's batches with its own. Each case
// cycles through 64 random in-limit states (free-flyer: translation in [-0.5, 0.5] m, a random
// unit quaternion), like our criterion benches.

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace pin = pinocchio;

static std::vector<Eigen::VectorXd> states(const pin::Model &model, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < 64; ++k) {
    Eigen::VectorXd q = pin::neutral(model);
    for (pin::JointIndex j = 1; j < (pin::JointIndex)model.njoints; ++j) {
      const auto &jm = model.joints[j];
      const int iq = jm.idx_q(), nq = jm.nq();
      if (jm.shortname() == "JointModelFreeFlyer") {
        for (int t = 0; t < 3; ++t) q[iq + t] = unit(rng) - 0.5;
        Eigen::Vector4d quat(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
        quat.normalize();
        q.segment<4>(iq + 3) = quat;
      } else if (nq == 1) {
        double lo = model.lowerPositionLimit[iq], hi = model.upperPositionLimit[iq];
        if (!std::isfinite(lo) || !std::isfinite(hi)) { lo = -M_PI; hi = M_PI; }
        q[iq] = lo + (hi - lo) * unit(rng);
      } else if (nq == 2) {
        double a = 2 * M_PI * unit(rng);
        q[iq] = std::cos(a);
        q[iq + 1] = std::sin(a);
      }
    }
    out.push_back(q);
  }
  return out;
}

int main(int argc, char **argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s LWR4.urdf HAND27.urdf LWR4_SDH2.urdf PALM_FRAME\n", argv[0]);
    return 2;
  }
  pin::Model lwr, hand, arm;
  pin::urdf::buildModel(argv[1], lwr);
  pin::urdf::buildModel(argv[2], hand);
  pin::urdf::buildModel(argv[3], arm);
  pin::Data dl(lwr), dh(hand), da(arm);
  auto ql = states(lwr, 1), qh = states(hand, 2), qa = states(arm, 3);
  const pin::FrameIndex palm = arm.getFrameId(argv[4]);
  if (palm >= arm.frames.size()) {
    std::fprintf(stderr, "no frame %s in %s\n", argv[4], argv[3]);
    return 2;
  }
  std::vector<pin::Data::Matrix6x> joint_jacobians(hand.njoints, pin::Data::Matrix6x::Zero(6, hand.nv));
  pin::Data::Matrix6x palm_jacobian = pin::Data::Matrix6x::Zero(6, arm.nv);

  std::vector<std::pair<std::string, std::function<void(std::size_t)>>> cases = {
      {"fk/lwr4 all links", [&](std::size_t i) { pin::forwardKinematics(lwr, dl, ql[i % 64]); }},
      {"fk/hand27 all links", [&](std::size_t i) { pin::forwardKinematics(hand, dh, qh[i % 64]); }},
      {"fk+all link frame jacobians/hand27",
       [&](std::size_t i) {
         pin::computeJointJacobians(hand, dh, qh[i % 64]);
         for (pin::JointIndex j = 1; j < (pin::JointIndex)hand.njoints; ++j)
           pin::getJointJacobian(hand, dh, j, pin::LOCAL_WORLD_ALIGNED, joint_jacobians[j]);
       }},
      {"fk+spatial jacobian/hand27",
       [&](std::size_t i) { pin::computeJointJacobians(hand, dh, qh[i % 64]); }},
      {"fk+palm frame jacobian/lwr4+sdh2",
       [&](std::size_t i) {
         pin::computeJointJacobians(arm, da, qa[i % 64]);
         pin::getFrameJacobian(arm, da, palm, pin::LOCAL_WORLD_ALIGNED, palm_jacobian);
       }},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) std::printf("%zu\t%s\n", k, cases[k].first.c_str());
  std::printf("ready\n");
  std::fflush(stdout);
  std::size_t k, n, i = 0;
  while (std::scanf("%zu %zu", &k, &n) == 2 && k < cases.size()) {
    auto &run = cases[k].second;
    auto s = std::chrono::steady_clock::now();
    for (std::size_t r = 0; r < n; ++r) run(i++);
    auto e = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - s).count();
    std::printf("%.0f\n", e);
    std::fflush(stdout);
  }
  // Keep the results alive.
  double sink = dl.oMi.back().translation().sum() + dh.J.sum() + palm_jacobian.sum();
  for (auto &j : joint_jacobians) sink += j.sum();
  std::fprintf(stderr, "checksum %g\n", sink);
  return 0;
}
