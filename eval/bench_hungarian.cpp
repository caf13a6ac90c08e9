// Times the assignment solver and the radius-aware point matching (lib/eval).
//   build/eval/bench_hungarian [N=1000] [REPEATS=3]
// Prints one line per case: the median wall time over the repeats, and the optimum found.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "sam/eval/hungarian.hpp"
#include "sam/eval/match.hpp"

namespace {

template <class F>
double median_ms(int repeats, F f) {
    std::vector<double> t;
    for (int i = 0; i < repeats; ++i) {
        const auto a = std::chrono::steady_clock::now();
        f();
        const auto b = std::chrono::steady_clock::now();
        t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
    std::mt19937 rng(42);
    using sam::eval::CostMatrix;

    {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        CostMatrix c(n, n);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < n; ++j) c.at(i, j) = u(rng);
        double cost = 0;
        const double ms = median_ms(repeats, [&] { cost = sam::eval::solve_assignment(c).total_cost; });
        std::printf("assignment %zux%zu uniform [0,1) costs: %.1f ms (optimum %.4f)\n", n, n, ms, cost);
    }
    {
        std::uniform_int_distribution<int> u(0, 100);
        CostMatrix c(n, n);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < n; ++j) c.at(i, j) = u(rng);
        double cost = 0;
        const double ms = median_ms(repeats, [&] { cost = sam::eval::solve_assignment(c).total_cost; });
        std::printf("assignment %zux%zu integer 0..100 costs (ties): %.1f ms (optimum %.0f)\n", n, n, ms, cost);
    }
    {
        // Pixel distances between two point clouds, as node matching without the component split.
        std::uniform_real_distribution<double> u(0.0, 1000.0);
        std::vector<sam::eval::Point> a(n), b(n);
        for (auto& p : a) p = {u(rng), u(rng)};
        for (auto& p : b) p = {u(rng), u(rng)};
        CostMatrix c(n, n);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < n; ++j) c.at(i, j) = std::hypot(a[i].x - b[j].x, a[i].y - b[j].y);
        double cost = 0;
        const double ms = median_ms(repeats, [&] { cost = sam::eval::solve_assignment(c).total_cost; });
        std::printf("assignment %zux%zu Euclidean distances: %.1f ms (optimum %.1f px)\n", n, n, ms, cost);

        // Predictions = annotations jittered by up to 15 px, plus 10% spurious ones.
        std::normal_distribution<double> jitter(0.0, 6.0);
        std::vector<sam::eval::Point> pred;
        for (const auto& p : b) pred.push_back({p.x + jitter(rng), p.y + jitter(rng)});
        for (std::size_t i = 0; i < n / 10; ++i) pred.push_back({u(rng), u(rng)});
        std::size_t pairs = 0;
        const double ms2 = median_ms(repeats, [&] { pairs = sam::eval::match_points(pred, b, 20.0).size(); });
        std::printf("match_points %zu predicted vs %zu annotated, radius 20 px: %.2f ms (%zu pairs)\n", pred.size(), b.size(), ms2, pairs);
        const double ms3 = median_ms(repeats, [&] { pairs = sam::eval::match_points(a, b, 20.0).size(); });
        std::printf("match_points %zu vs %zu unrelated clouds, radius 20 px: %.2f ms (%zu pairs)\n", a.size(), b.size(), ms3, pairs);
    }
    return 0;
}
