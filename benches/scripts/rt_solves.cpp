// eiquadprog-rt's cold solves alone, in a loop (benches/scripts/rt_instructions.sh counts their
// instructions under callgrind). Reads the text form of the compare tool's to_txt.py.
#include <iostream>
#include <cstdlib>
#include <eiquadprog/eiquadprog-rt.hpp>
using namespace Eigen;
int main(int argc, char** argv) {
  int n, me, mi; std::cin >> n >> me >> mi;
  Matrix<double, RT_N, RT_N> P; Matrix<double, RT_N, 1> q, x;
  Matrix<double, RT_ME, RT_N> A; Matrix<double, RT_ME, 1> b;
  Matrix<double, RT_MI, RT_N> C; Matrix<double, RT_MI, 1> c0;
  for (int i = 0; i < n; ++i) for (int j = 0; j < n; ++j) std::cin >> P(i, j);
  for (int i = 0; i < n; ++i) std::cin >> q(i);
  for (int i = 0; i < me; ++i) for (int j = 0; j < n; ++j) std::cin >> A(i, j);
  for (int i = 0; i < me; ++i) std::cin >> b(i);
  for (int i = 0; i < mi; ++i) for (int j = 0; j < n; ++j) std::cin >> C(i, j);
  for (int i = 0; i < mi; ++i) std::cin >> c0(i);
  int reps = argc > 1 ? atoi(argv[1]) : 1;
  eiquadprog::solvers::RtEiquadprog<RT_N, RT_ME, RT_MI> rt;
  int status = 0;
  for (int r = 0; r < reps; ++r) {
    Matrix<double, RT_N, RT_N> Pw = P;  // (the solve factors its P in place)
    status |= static_cast<int>(rt.solve_quadprog(Pw, q, A, b, C, c0, x));
  }
  std::cout << "status " << status << " objective " << 0.5 * x.dot(P * x) + q.dot(x) << "\n";
  return status != 0;
}
