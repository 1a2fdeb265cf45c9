// Pinocchio's ABA (forward dynamics) per call in C++, for benches/rhs.sh: the same
// state as benches/rhs/bench.rs (q_i = 0.3 sin(i + 1), v_i = 0.3 sin(n + i + 1), zero
// torques), best of 7 runs of 200,000 calls. Built by benches/rhs.sh against the
// headers and libraries of the `pin` wheel (pip), -O3 -march=native.
//   pinocchio_aba ROBOT.urdf [--floating]
// With --floating the root is a free flyer (`eomgen import urdf --floating-base`): the
// state is eomgen's (the root's position, z-y-x angles yaw, pitch, roll, the joints),
// turned into Pinocchio's (position, quaternion; v = (R^T p', E (yaw', pitch', roll'))
// in the root's frame) before timing, and the printed ddq is mapped back to eomgen's
// q'' = T^-1 (a - T' q') after it.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const bool floating = argc == 3 && std::string(argv[2]) == "--floating";
  if (argc != 2 && !floating) {
    std::fprintf(stderr, "usage: %s ROBOT.urdf [--floating]\n", argv[0]);
    return 2;
  }
  // Never destroyed: the wheel's libraries and this file may disagree on the layout of
  // members that only the destructor touches; the program ends with _Exit.
  auto* model = new pinocchio::Model();
  if (floating) {
    pinocchio::urdf::buildModel(argv[1], pinocchio::JointModelFreeFlyer(), *model);
  } else {
    pinocchio::urdf::buildModel(argv[1], *model);
  }
  auto* data = new pinocchio::Data(*model);
  const int n = model->nv;
  if (model->nq != n + (floating ? 1 : 0)) {
    std::fprintf(stderr, "joints with nq != nv (continuous joints) are not supported here\n");
    return 2;
  }
  Eigen::VectorXd q(model->nq), v(n), tau = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qe(n), qde(n);
  for (int i = 0; i < n; ++i) {
    qe[i] = 0.3 * std::sin(i + 1.0);
    qde[i] = 0.3 * std::sin(n + i + 1.0);
  }
  Eigen::Matrix3d r, e;
  Eigen::Vector3d e_dot_rates;
  if (floating) {
    const double yaw = qe[3], pitch = qe[4], roll = qe[5], dy = qde[3], dp = qde[4], dr = qde[5];
    r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const double cy = std::cos(pitch), sy = std::sin(pitch), cx = std::cos(roll), sx = std::sin(roll);
    e << -sy, 0, 1, cy * sx, cx, 0, cy * cx, -sx, 0;
    e_dot_rates << -dy * dp * cy, -dp * dr * sx + dy * (-dp * sy * sx + dr * cy * cx),
        -dp * dr * cx + dy * (-dp * sy * cx - dr * cy * sx);
    Eigen::Quaterniond quat(r);
    q.head<3>() = qe.head<3>();
    q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    q.tail(n - 6) = qe.tail(n - 6);
    v.head<3>() = r.transpose() * qde.head<3>();
    v.segment<3>(3) = e * qde.segment<3>(3);
    v.tail(n - 6) = qde.tail(n - 6);
  } else {
    q = qe;
    v = qde;
  }
  const int calls = 200000;
  double best = 1e9;
  for (int r = 0; r < 7; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < calls; ++k) {
      pinocchio::aba(*model, *data, q, v, tau);
      asm volatile("" : : "r"(data->ddq.data()) : "memory");
    }
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / calls;
    if (dt < best) best = dt;
  }
  std::printf("pinocchio aba (C++, %s): %.3f us per call (best of 7 x %d)\n", PINOCCHIO_ABA_BUILD, best * 1e6, calls);
  Eigen::VectorXd ddq = data->ddq;
  if (floating) {
    // q'' = T^-1 (a - T' q'), T' q' = (-w x v_lin, E' rates, 0).
    Eigen::Vector3d v_lin = v.head<3>(), w = v.segment<3>(3);
    Eigen::Vector3d lin = ddq.head<3>() + w.cross(v_lin), ang = ddq.segment<3>(3) - e_dot_rates;
    ddq.head<3>() = r * lin;
    ddq.segment<3>(3) = e.inverse() * ang;
  }
  std::printf("pinocchio aba ddq:");
  for (int i = 0; i < n; ++i) std::printf(" %.17g", ddq[i]);
  std::printf("\n");
  std::fflush(stdout);
  std::_Exit(0);
}
