// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Cached neighbour pairs (a Verlet list) built on a cell grid.
///
/// We build our own grid instead of querying a k-d tree per particle because
/// the same sort that bins particles into cells also yields (a) a
/// cache-friendly particle order and (b) the slab blocks that let two threads
/// accumulate symmetric pair forces without locks and with a summation order
/// that does not depend on the thread count (see ForceField).

#include <Eigen/Core>
#include <vector>

namespace surfel::model {

class NeighbourList {
public:
    /// Builds the list of unordered pairs closer than `radius`. Each pair is
    /// stored once, under its owner: the particle in the lower cell along the
    /// major axis (or the earlier one in the same cell).
    /// `threads` search the cells' pairs (the list is the same for any count).
    void build(const std::vector<Eigen::Vector3d>& p, double radius, int targetBlocks = 64, int threads = 1);

    /// True when some particle has moved more than `halfSkin` since the build
    /// (or the particle count changed), so a pair may have entered the cutoff.
    bool stale(const std::vector<Eigen::Vector3d>& p, double halfSkin, int threads = 1) const;

    /// Traversal order of owners: particles sorted by cell, major axis first.
    const std::vector<int>& order() const { return m_order; }
    /// Pairs of the owner at traversal position k: partner[offset[k] .. offset[k+1]).
    const std::vector<int>& offset() const { return m_offset; }
    const std::vector<int>& partner() const { return m_partner; }
    /// Blocks of traversal positions [blockBegin[b], blockBegin[b+1]); the
    /// partners of block b lie in blocks b and b+1 only.
    const std::vector<int>& blockBegin() const { return m_blockBegin; }
    int blockCount() const { return int(m_blockBegin.size()) - 1; }

    std::size_t pairCount() const { return m_partner.size(); }
    int builds() const { return m_builds; }
    void invalidate() { m_valid = false; }
    bool valid() const { return m_valid; }

    /// After the particles were permuted (new index k holds old order[k]),
    /// rename the indices stored here accordingly.
    void relabel(const std::vector<int>& order);

private:
    std::vector<int> m_order, m_offset, m_partner, m_blockBegin;
    std::vector<Eigen::Vector3d> m_builtAt;
    int m_builds = 0;
    bool m_valid = false;
};

}  // namespace surfel::model
