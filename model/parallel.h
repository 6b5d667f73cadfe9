// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Parallel loops whose results do not depend on the thread count.

#include <vector>

namespace surfel::model {

/// Sum of f(i) for i in [0, n): fixed chunks summed in parallel, then the
/// chunk sums in order, so the rounding is the same for any thread count.
template <class F>
double deterministicSum(int n, int threads, F f) {
    constexpr int kChunk = 4096;
    const int chunks = (n + kChunk - 1) / kChunk;
    std::vector<double> partial(chunks, 0.0);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1 && chunks > 1)
    for (int c = 0; c < chunks; ++c) {
        double s = 0;
        const int end = (c + 1) * kChunk < n ? (c + 1) * kChunk : n;
        for (int i = c * kChunk; i < end; ++i) s += f(i);
        partial[c] = s;
    }
    double total = 0;
    for (double s : partial) total += s;
    return total;
}

}  // namespace surfel::model
