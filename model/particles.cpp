// SPDX-License-Identifier: GPL-3.0-or-later
#include "particles.h"

#include <cmath>

namespace surfel::model {

ParticleId ParticleSet::add(const ParticleInit& init, ParticleId forcedId) {
    ParticleId pid = forcedId ? forcedId : m_nextId;
    if (pid == 0 || m_index.count(pid)) return 0;
    m_nextId = std::max(m_nextId, pid + 1);
    m_index.emplace(pid, size());
    id.push_back(pid);
    p.push_back(init.p);
    // keep an already unit quaternion bit-exact (scene files round-trip)
    q.push_back(std::abs(init.q.squaredNorm() - 1) < 1e-14 ? init.q : init.q.normalized());
    v.push_back(init.v);
    omega.push_back(init.omega);
    mass.push_back(init.mass);
    inertia.push_back(init.inertia);
    heat.push_back(init.heat);
    scale.push_back(init.scale);
    flags.push_back(init.flags & ~ParticleFlag::Asleep);   // a new particle starts awake
    calm.push_back(0);
    calmSpeed.push_back(-1);
    restP.push_back(init.p);
    restFlags.push_back(0);
    return pid;
}

int ParticleSet::indexOf(ParticleId pid) const {
    auto it = m_index.find(pid);
    return it == m_index.end() ? -1 : it->second;
}

ParticleInit ParticleSet::get(int i) const {
    return {p[i], q[i], v[i], omega[i], mass[i], inertia[i], flags[i], heat[i], scale[i]};
}

bool ParticleSet::remove(ParticleId pid) {
    const int i = indexOf(pid);
    if (i < 0) return false;
    removeAt(i);
    return true;
}

void ParticleSet::removeAt(int i) {
    const int last = size() - 1;
    m_index.erase(id[i]);
    if (i != last) {
        id[i] = id[last];
        p[i] = p[last];
        q[i] = q[last];
        v[i] = v[last];
        omega[i] = omega[last];
        mass[i] = mass[last];
        inertia[i] = inertia[last];
        heat[i] = heat[last];
        scale[i] = scale[last];
        flags[i] = flags[last];
        calm[i] = calm[last];
        calmSpeed[i] = calmSpeed[last];
        restP[i] = restP[last];
        restFlags[i] = restFlags[last];
        m_index[id[i]] = i;
    }
    id.pop_back();
    p.pop_back();
    q.pop_back();
    v.pop_back();
    omega.pop_back();
    mass.pop_back();
    inertia.pop_back();
    heat.pop_back();
    scale.pop_back();
    flags.pop_back();
    calm.pop_back();
    calmSpeed.pop_back();
    restP.pop_back();
    restFlags.pop_back();
}

void ParticleSet::clear() {
    *this = ParticleSet();
}

template <class T>
static void permuteVector(std::vector<T>& a, const std::vector<int>& order) {
    std::vector<T> out;
    out.reserve(a.size());
    for (int k : order) out.push_back(a[k]);
    a.swap(out);
}

void ParticleSet::permute(const std::vector<int>& order) {
    permuteVector(id, order);
    permuteVector(p, order);
    permuteVector(q, order);
    permuteVector(v, order);
    permuteVector(omega, order);
    permuteVector(mass, order);
    permuteVector(inertia, order);
    permuteVector(heat, order);
    permuteVector(scale, order);
    permuteVector(flags, order);
    permuteVector(calm, order);
    permuteVector(calmSpeed, order);
    permuteVector(restP, order);
    permuteVector(restFlags, order);
    for (int i = 0; i < size(); ++i) m_index[id[i]] = i;
}

Quat frameFromNormal(const Vec3& nIn) {
    const Vec3 n = nIn.normalized();
    if (n.z() < -1 + 1e-9) return Quat(0, 1, 0, 0);   // pi about x
    return Quat(1 + n.z(), -n.y(), n.x(), 0).normalized();
}

}  // namespace surfel::model
