// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Each particle's umbrella of triangles, seen in its tangent plane. The
/// triangulation takes a triangle only where it overlaps none of the
/// triangles its corners already have (see triangulate.h): triangles that
/// overlap pass the empty-sphere rule together where particles sit off a
/// common plane, and kept, they run a shared edge the same way and split a
/// corner's triangles into several fans.

#include "triangulate.h"

#include <vector>

namespace surfel::model::meshing {

/// Angles about a particle, counter-clockwise about its normal (radians).
struct Sector {
    double from, span;   // span in [0, 2 pi)
};

/// Whether two sectors of one particle share more than a ray.
bool overlap(const Sector& a, const Sector& b);

/// The tangent plane of each oriented particle.
class TangentFrames {
public:
    /// `oriented[v]`: whether particle v has a tangent plane (normal n[v]).
    TangentFrames(const std::vector<Vec3>& p, const std::vector<Vec3>& n, std::vector<char> oriented);

    bool oriented(int v) const { return m_oriented[v] != 0; }
    /// The counter-clockwise turn about the oriented particle v from the ray
    /// to a to the ray to b, in [0, 2 pi).
    double turn(int v, int a, int b) const;
    /// The sector that face f covers at its corner k (an oriented particle):
    /// from the ray to the next corner round to the ray to the one after.
    Sector sector(const Face& f, int k) const;

private:
    double angle(int v, int w) const;

    const std::vector<Vec3>& m_p;
    std::vector<Vec3> m_t1, m_t2;
    std::vector<char> m_oriented;
};

/// The sectors that each particle's faces cover. Unoriented particles
/// (a crease has no tangent plane) have none and refuse nothing.
class Umbrellas {
public:
    Umbrellas(const TangentFrames& frames, int particles) : m_frames(frames), m_head(particles, -1) {}

    /// No oriented corner of f has a face overlapping it, and f faces the
    /// way of each (its sector there is under half a turn).
    bool fits(const Face& f) const;
    void add(const Face& f);
    /// The same, with f's sectors at its corners given (`sectors[k]` as
    /// TangentFrames::sector(f, k) gives it; unoriented corners' unread):
    /// a caller trying many faces computes them beforehand, on every thread.
    bool fits(const Face& f, const Sector* sectors) const;
    void add(const Face& f, const Sector* sectors);
    /// Takes back the sectors of a face added before.
    void remove(const Face& f);

private:
    void sectorsOf(const Face& f, Sector* out) const;
    struct Node {
        Sector sector;
        int next;
    };
    const TangentFrames& m_frames;
    std::vector<int> m_head;   // each particle's first sector, -1 for none
    std::vector<Node> m_nodes;
};

}  // namespace surfel::model::meshing
