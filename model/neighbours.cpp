// SPDX-License-Identifier: GPL-3.0-or-later
#include "neighbours.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace surfel::model {

namespace {

using Cell = std::array<std::int64_t, 3>;   // (major, second, third) axis

struct CellRange {
    Cell cell;
    std::uint64_t key;   // pack(cell)
    int begin, end;      // traversal positions
};

/// Cells as one integer, 21 bits an axis, major axis highest: the integers
/// sort as the cells do lexicographically. Sorting and finding cells by
/// std::array compared with memcmp was a third of a build. A scene longer
/// than 2^21 cells along an axis has its far cells merged into the last
/// (still correct: the search checks distances; only slower).
constexpr std::int64_t kLastCell = (std::int64_t(1) << 21) - 1;
std::uint64_t pack(const Cell& c) {
    return std::uint64_t(c[0]) << 42 | std::uint64_t(c[1]) << 21 | std::uint64_t(c[2]);
}

/// The 13 neighbour offsets lexicographically after (0, 0, 0): visiting
/// them (plus the own cell) from every cell meets each pair of adjacent
/// cells once. All have a major-axis offset of 0 or +1.
std::vector<Cell> forwardOffsets() {
    std::vector<Cell> out;
    for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
            for (int c = -1; c <= 1; ++c) {
                const Cell d{a, b, c};
                if (d > Cell{0, 0, 0}) out.push_back(d);
            }
    return out;
}

}  // namespace

void NeighbourList::build(const std::vector<Eigen::Vector3d>& p, double radius, int targetBlocks, int threads) {
    const int n = int(p.size());
    m_order.resize(n);
    m_offset.assign(n + 1, 0);
    m_partner.clear();
    m_blockBegin.assign(1, 0);
    m_builtAt = p;
    m_valid = true;
    ++m_builds;
    if (n == 0) return;

    // axes by decreasing extent, so slabs cut the longest side
    Eigen::Vector3d lo = p[0], hi = p[0];
    for (const auto& x : p) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
    }
    std::array<int, 3> axis{0, 1, 2};
    const Eigen::Vector3d ext = hi - lo;
    std::sort(axis.begin(), axis.end(), [&](int a, int b) { return ext[a] > ext[b]; });

    const double inv = 1.0 / radius;
    std::vector<Cell> cellOf(n);
    std::vector<std::pair<std::uint64_t, int>> sorted(n);   // (cell key, particle): ties by index
    for (int i = 0; i < n; ++i) {
        for (int d = 0; d < 3; ++d)
            cellOf[i][d] = std::int64_t(
                std::clamp(std::floor((p[i][axis[d]] - lo[axis[d]]) * inv), 0.0, double(kLastCell)));
        sorted[i] = {pack(cellOf[i]), i};
    }
    std::sort(sorted.begin(), sorted.end());
    for (int k = 0; k < n; ++k) m_order[k] = sorted[k].second;

    std::vector<CellRange> cells;
    for (int k = 0; k < n; ++k) {
        const std::uint64_t key = sorted[k].first;
        if (cells.empty() || cells.back().key != key) cells.push_back({cellOf[m_order[k]], key, k, k});
        cells.back().end = k + 1;
    }
    auto findCell = [&](const Cell& c) -> const CellRange* {
        for (std::int64_t x : c)
            if (x < 0 || x > kLastCell) return nullptr;
        const std::uint64_t key = pack(c);
        auto it = std::lower_bound(cells.begin(), cells.end(), key,
                                   [](const CellRange& r, std::uint64_t x) { return r.key < x; });
        return it != cells.end() && it->key == key ? &*it : nullptr;
    };

    // The pairs, cell by cell, in `parts` contiguous runs of cells, each on
    // its own thread into its own list; the lists are then joined in order,
    // so the result is the serial one for any thread count.
    static const std::vector<Cell> offsets = forwardOffsets();
    const double r2 = radius * radius;
    const int parts = std::max(1, std::min<int>(threads, int(cells.size())));
    std::vector<std::vector<int>> found(parts);
#pragma omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1)
    for (int t = 0; t < parts; ++t) {
        std::vector<int>& out = found[t];
        const std::size_t c0 = cells.size() * t / parts, c1 = cells.size() * (t + 1) / parts;
        out.reserve(std::size_t(cells[c1 - 1].end - cells[c0].begin) * 16);
        std::vector<const CellRange*> stencil;
        for (std::size_t c = c0; c < c1; ++c) {
            const CellRange& cr = cells[c];
            stencil.clear();
            for (const Cell& d : offsets)
                if (const CellRange* other = findCell({cr.cell[0] + d[0], cr.cell[1] + d[1], cr.cell[2] + d[2]}))
                    stencil.push_back(other);
            for (int k = cr.begin; k < cr.end; ++k) {
                const int i = m_order[k];
                const Eigen::Vector3d pi = p[i];
                for (int l = k + 1; l < cr.end; ++l)
                    if ((p[m_order[l]] - pi).squaredNorm() < r2) out.push_back(m_order[l]);
                for (const CellRange* o : stencil)
                    for (int l = o->begin; l < o->end; ++l)
                        if ((p[m_order[l]] - pi).squaredNorm() < r2) out.push_back(m_order[l]);
                m_offset[k + 1] = int(out.size());   // within this run; shifted below
            }
        }
    }
    std::size_t total = 0;
    for (int t = 0; t < parts; ++t) {
        const std::size_t c0 = cells.size() * t / parts, c1 = cells.size() * (t + 1) / parts;
        for (int k = cells[c0].begin; k < cells[c1 - 1].end; ++k) m_offset[k + 1] += int(total);
        total += found[t].size();
    }
    m_partner.reserve(total);
    for (const std::vector<int>& f : found) m_partner.insert(m_partner.end(), f.begin(), f.end());

    // Blocks are runs of whole slabs (cells with one major coordinate), closed
    // once they hold about n / targetBlocks particles. Partners are in the same
    // or the next slab, hence in the same or the next block.
    const int want = std::max(1, n / std::max(1, targetBlocks));
    int inBlock = 0;
    for (std::size_t c = 0; c < cells.size(); ++c) {
        inBlock += cells[c].end - cells[c].begin;
        const bool slabEnds = c + 1 == cells.size() || cells[c + 1].cell[0] != cells[c].cell[0];
        if (slabEnds && (inBlock >= want || c + 1 == cells.size())) {
            m_blockBegin.push_back(cells[c].end);
            inBlock = 0;
        }
    }
}

bool NeighbourList::stale(const std::vector<Eigen::Vector3d>& p, double halfSkin, int threads) const {
    if (!m_valid || p.size() != m_builtAt.size()) return true;
    const double h2 = halfSkin * halfSkin;
    const int n = int(p.size());
    int moved = 0;
#pragma omp parallel for reduction(+ : moved) schedule(static) num_threads(threads) if (threads > 1)
    for (int i = 0; i < n; ++i) moved += (p[i] - m_builtAt[i]).squaredNorm() > h2;
    return moved > 0;
}

void NeighbourList::relabel(const std::vector<int>& order) {
    std::vector<int> newIndex(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) newIndex[order[k]] = int(k);
    for (int& i : m_order) i = newIndex[i];
    for (int& j : m_partner) j = newIndex[j];
    std::vector<Eigen::Vector3d> built(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) built[k] = m_builtAt[order[k]];
    m_builtAt.swap(built);
}

}  // namespace surfel::model
