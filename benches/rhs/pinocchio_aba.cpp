// Pinocchio's ABA (forward dynamics) per call in C++, for benches/rhs.sh: the same
// state as benches/rhs/bench.rs (q_i = 0.3 sin(i + 1), v_i = 0.3 sin(n + i + 1), zero
// torques), best of 7 runs of 200,000 calls. Built by benches/rhs.sh against the
// headers and libraries of the `pin` wheel (pip), -O3 -march=native.
//   pinocchio_aba ROBOT.urdf
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s ROBOT.urdf\n", argv[0]);
    return 2;
  }
  // Never destroyed: the wheel's libraries and this file may disagree on the layout of
  // members that only the destructor touches; the program ends with _Exit.
  auto* model = new pinocchio::Model();
  pinocchio::urdf::buildModel(argv[1], *model);
  auto* data = new pinocchio::Data(*model);
  const int n = model->nv;
  if (model->nq != n) {
    std::fprintf(stderr, "joints with nq != nv (continuous joints) are not supported here\n");
    return 2;
  }
  Eigen::VectorXd q(n), v(n), tau = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    q[i] = 0.3 * std::sin(i + 1.0);
    v[i] = 0.3 * std::sin(n + i + 1.0);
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
  std::printf("pinocchio aba ddq:");
  for (int i = 0; i < n; ++i) std::printf(" %.17g", data->ddq[i]);
  std::printf("\n");
  std::fflush(stdout);
  std::_Exit(0);
}
