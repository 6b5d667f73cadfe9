// SPDX-License-Identifier: GPL-3.0-or-later
#include "umbrella.h"

#include <cmath>
#include <numbers>

namespace surfel::model::meshing {

namespace {

double wrap(double a) {
    a = std::fmod(a, 2 * std::numbers::pi);
    return a < 0 ? a + 2 * std::numbers::pi : a;
}

}  // namespace

bool overlap(const Sector& a, const Sector& b) {
    // the faces of one fan share the rays between them exactly; a margin
    // far below any real overlap keeps rounding from parting them
    constexpr double kMargin = 1e-9;
    return wrap(b.from - a.from) < a.span - kMargin || wrap(a.from - b.from) < b.span - kMargin;
}

TangentFrames::TangentFrames(const std::vector<Vec3>& p, const std::vector<Vec3>& n, std::vector<char> oriented)
    : m_p(p), m_t1(p.size(), Vec3::Zero()), m_t2(p.size(), Vec3::Zero()), m_oriented(std::move(oriented)) {
    m_oriented.resize(p.size(), 0);
    for (std::size_t v = 0; v < p.size(); ++v) {
        if (!m_oriented[v] || v >= n.size() || n[v].squaredNorm() == 0) {
            m_oriented[v] = 0;
            continue;
        }
        const Vec3 normal = n[v].normalized();
        m_t1[v] = normal.unitOrthogonal();
        m_t2[v] = normal.cross(m_t1[v]);
    }
}

double TangentFrames::angle(int v, int w) const {
    const Vec3 d = m_p[w] - m_p[v];
    return std::atan2(d.dot(m_t2[v]), d.dot(m_t1[v]));
}

double TangentFrames::turn(int v, int a, int b) const { return wrap(angle(v, b) - angle(v, a)); }

Sector TangentFrames::sector(const Face& f, int k) const {
    const int v = f[k], a = f[(k + 1) % 3], b = f[(k + 2) % 3];
    return {angle(v, a), turn(v, a, b)};
}

void Umbrellas::sectorsOf(const Face& f, Sector* out) const {
    for (int k = 0; k < 3; ++k)
        if (m_frames.oriented(f[k])) out[k] = m_frames.sector(f, k);
}

bool Umbrellas::fits(const Face& f) const {
    Sector sectors[3];
    sectorsOf(f, sectors);
    return fits(f, sectors);
}

bool Umbrellas::fits(const Face& f, const Sector* sectors) const {
    for (int k = 0; k < 3; ++k) {
        if (!m_frames.oriented(f[k])) continue;
        const Sector& s = sectors[k];
        if (s.span >= std::numbers::pi) return false;   // seen from behind
        for (int node = m_head[f[k]]; node >= 0; node = m_nodes[node].next)
            if (overlap(s, m_nodes[node].sector)) return false;
    }
    return true;
}

void Umbrellas::add(const Face& f) {
    Sector sectors[3];
    sectorsOf(f, sectors);
    add(f, sectors);
}

void Umbrellas::add(const Face& f, const Sector* sectors) {
    for (int k = 0; k < 3; ++k) {
        const int v = f[k];
        if (!m_frames.oriented(v)) continue;
        m_nodes.push_back({sectors[k], m_head[v]});
        m_head[v] = int(m_nodes.size()) - 1;
    }
}

void Umbrellas::remove(const Face& f) {
    for (int k = 0; k < 3; ++k) {
        const int v = f[k];
        if (!m_frames.oriented(v)) continue;
        // the same face gives the same sector to the bit
        const Sector s = m_frames.sector(f, k);
        for (int* link = &m_head[v]; *link >= 0; link = &m_nodes[*link].next)
            if (m_nodes[*link].sector.from == s.from && m_nodes[*link].sector.span == s.span) {
                *link = m_nodes[*link].next;
                break;
            }
    }
}

}  // namespace surfel::model::meshing
