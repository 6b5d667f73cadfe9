// SPDX-License-Identifier: GPL-3.0-or-later
#include "scene_file.h"

#include "../param_table.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>

namespace surfel::model::io {

namespace {

constexpr double kMaxExactInteger = 9007199254740992.0;   // 2^53

QJsonArray vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

QJsonObject paramsToJson(const Params& p) {
    QJsonObject o;
    for (const ParamDef& d : paramTable()) {
        switch (d.type) {
        case ParamDef::Type::Number: o[d.key] = d.get(p); break;
        case ParamDef::Type::Integer: o[d.key] = int(d.get(p)); break;
        case ParamDef::Type::Switch: o[d.key] = d.get(p) != 0; break;
        }
    }
    o["spacing"] = toString(p.spacing);
    o["integrator"] = toString(p.integrator);
    o["gravity"] = vec(p.gravity);
    return o;
}

QJsonArray quat(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// A solid's shape and pose (also the region of a timeline action).
QJsonObject shapeToJson(const Solid& so) {
    QJsonObject o{{"shape", toString(so.shape)}, {"position", vec(so.position)},
                  {"frame", quat(so.frame)}, {"size", vec(so.size)}};
    if (so.mesh) {
        QJsonArray v, t;
        for (const Vec3& x : so.mesh->vertices())
            for (int d = 0; d < 3; ++d) v.append(x[d]);
        for (const auto& tri : so.mesh->triangles())
            for (int d = 0; d < 3; ++d) t.append(tri[d]);
        o["mesh"] = QJsonObject{{"vertices", v}, {"triangles", t}};
    }
    return o;
}

/// A solid with its settings. A mover's held list names only live particles:
/// a held particle deleted since (trapped, crowded, erased) is dropped here,
/// where it is inert, rather than written as a reference the loader refuses.
QJsonObject solidToJson(const Solid& so, const ParticleSet& s) {
    QJsonObject o = shapeToJson(so);
    o["id"] = double(so.id);
    o["name"] = QString::fromStdString(so.name);
    o["role"] = toString(so.role);
    o["stiffness"] = so.stiffness;
    o["align"] = so.align;
    o["margin"] = so.margin;
    o["reach"] = so.reach;
    o["friction"] = so.friction;
    o["traps"] = so.traps;
    o["heat"] = so.heat;
    o["heat_reach"] = so.heatReach;
    o["active"] = so.active;
    if (!so.held.empty()) {
        QJsonArray held;
        for (ParticleId pid : so.held)
            if (s.indexOf(pid) >= 0) held.append(double(pid));
        if (!held.isEmpty()) o["held"] = held;
    }
    return o;
}

QJsonObject timelineToJson(const World& w) {
    QJsonArray keys, actions;
    for (const SolidKey& k : w.timeline().keys)
        keys.append(QJsonObject{{"solid", double(k.solid)}, {"step", double(k.step)},
                                {"position", vec(k.position)}, {"frame", quat(k.frame)}});
    for (const TimelineAction& a : w.timeline().actions) {
        QJsonObject o{{"step", double(a.step)}, {"kind", toString(a.kind)}, {"amount", a.amount}};
        if (a.kind == ActionKind::Activate || a.kind == ActionKind::Deactivate) o["solid"] = double(a.solid);
        else o["region"] = shapeToJson(a.region);
        actions.append(o);
    }
    return {{"keys", keys}, {"actions", actions}, {"length", double(w.timeline().length)}, {"clock", double(w.timelineClock())}, {"playing", w.playing()}};
}

/// Reads and checks JSON, throwing SceneError("<name>: <problem>").
class Reader {
public:
    explicit Reader(QString name) : m_name(std::move(name)) {}

    [[noreturn]] void fail(const QString& what) const {
        throw SceneError((m_name + ": " + what).toStdString());
    }

    double number(const QJsonValue& v, const QString& what) const {
        if (!v.isDouble()) fail(what + " must be a number");
        const double d = v.toDouble();
        if (!std::isfinite(d)) fail(what + " is not finite");
        return d;
    }

    /// A version 1 file's number restated in the scene's units: refused where
    /// the restating takes it past the range of numbers (a spring of stiffness
    /// 1e308 at r0 = 2 read as infinite and was saved as no number at all,
    /// found by fuzz_scene).
    double restated(double value, double factor, const QString& what) const {
        const double d = value * factor;
        if (!std::isfinite(d) || (value != 0 && d == 0)) fail(what + " is out of range in this build's units");
        return d;
    }

    int integer(const QJsonValue& v, const QString& what) const {
        const double d = number(v, what);
        if (d != std::floor(d) || std::abs(d) > 1e9) fail(what + " must be an integer");
        return int(d);
    }

    QJsonArray array(const QJsonObject& o, const char* key, qsizetype expected) const {
        const QJsonValue v = o.value(key);
        if (!v.isArray()) fail(QString("particles.%1 is missing or not an array").arg(key));
        QJsonArray a = v.toArray();
        if (a.size() != expected)
            fail(QString("particles.%1 has %2 values, expected %3").arg(key).arg(a.size()).arg(expected));
        return a;
    }

    Vec3 vec3(const QJsonArray& a, qsizetype i, const QString& what) const {
        Vec3 v;
        for (int d = 0; d < 3; ++d) v[d] = number(a[3 * i + d], what);
        return v;
    }

    bool boolean(const QJsonValue& v, const QString& what) const {
        if (!v.isBool()) fail(what + " must be true or false");
        return v.toBool();
    }

    Vec3 vec3(const QJsonValue& v, const QString& what) const {
        const QJsonArray a = v.toArray();
        if (!v.isArray() || a.size() != 3) fail(what + " must be [x, y, z]");
        return vec3(a, 0, what);
    }

    Quat quat(const QJsonValue& v, const QString& what) const {
        const QJsonArray a = v.toArray();
        if (!v.isArray() || a.size() != 4) fail(what + " must be [w, x, y, z]");
        const Quat q(number(a[0], what), number(a[1], what), number(a[2], what), number(a[3], what));
        if (q.norm() < 1e-6) fail(what + " is not a rotation (zero quaternion)");
        // kept bit for bit when it is a unit quaternion already, so files round-trip exactly
        return std::abs(q.norm() - 1) < 1e-12 ? q : q.normalized();
    }

    std::uint64_t step(const QJsonValue& v, const QString& what) const {
        const double d = number(v, what);
        if (d < 0 || d != std::floor(d) || d > kMaxExactInteger) fail(what + " must be a non-negative integer");
        return std::uint64_t(d);
    }

    /// Shape and pose of a solid or region.
    Solid shape(const QJsonObject& o, const QString& what) const {
        Solid so;
        if (!parseSolidShape(o["shape"].toString().toStdString(), so.shape))
            fail(what + " shape must be plane, sphere, cylinder, box, mesh or torus");
        so.position = vec3(o["position"], what + " position");
        if (o.contains("frame")) so.frame = quat(o["frame"], what + " frame");
        if (o.contains("size")) so.size = vec3(o["size"], what + " size");
        if (so.shape == SolidShape::Mesh) {
            const QJsonObject m = o["mesh"].toObject();
            const QJsonArray v = m["vertices"].toArray(), t = m["triangles"].toArray();
            if (v.isEmpty() || v.size() % 3 || t.isEmpty() || t.size() % 3)
                fail(what + " mesh needs vertices [x, y, z, ...] and triangles [a, b, c, ...]");
            std::vector<Vec3> verts;
            std::vector<Eigen::Vector3i> tris;
            for (qsizetype i = 0; i < v.size() / 3; ++i) verts.push_back(vec3(v, i, what + " mesh vertex"));
            for (qsizetype i = 0; i < t.size() / 3; ++i)
                tris.emplace_back(integer(t[3 * i], what + " mesh triangle"), integer(t[3 * i + 1], what + " mesh triangle"),
                                  integer(t[3 * i + 2], what + " mesh triangle"));
            try {
                so.mesh = std::make_shared<TriangleMesh>(std::move(verts), std::move(tris));
            } catch (const std::invalid_argument& e) {
                fail(what + ": " + e.what());
            }
        }
        return so;
    }

    Solid solid(const QJsonObject& o, const QString& what) const {
        Solid so = shape(o, what);
        so.id = std::uint32_t(step(o["id"], what + " id"));
        so.name = o["name"].toString().toStdString();
        if (!parseSolidRole(o["role"].toString().toStdString(), so.role))
            fail(what + " role must be shaper, attractor, mover or eraser");
        auto opt = [&](const char* key, double& field) {
            if (o.contains(key)) field = number(o[key], what + " " + key);
        };
        opt("stiffness", so.stiffness);
        opt("align", so.align);
        opt("margin", so.margin);
        opt("reach", so.reach);
        opt("friction", so.friction);
        opt("heat", so.heat);
        opt("heat_reach", so.heatReach);
        if (o.contains("active")) so.active = boolean(o["active"], what + " active");
        if (o.contains("traps")) so.traps = boolean(o["traps"], what + " traps");
        for (const QJsonValue v : o["held"].toArray()) so.held.push_back(ParticleId(step(v, what + " held id")));
        const auto problems = so.problems();
        if (!problems.empty()) fail(QString::fromStdString(problems.front()));
        return so;
    }

    void timeline(const QJsonObject& o, World& w) const {
        for (const QJsonValue v : o["keys"].toArray()) {
            const QJsonObject k = v.toObject();
            SolidKey key;
            key.solid = std::uint32_t(step(k["solid"], "timeline key solid"));
            key.step = step(k["step"], "timeline key step");
            key.position = vec3(k["position"], "timeline key position");
            key.frame = k.contains("frame") ? quat(k["frame"], "timeline key frame") : Quat::Identity();
            if (!w.solid(key.solid)) fail(QString("a timeline key names solid %1, which does not exist").arg(key.solid));
            w.timeline().keys.push_back(key);
        }
        for (const QJsonValue v : o["actions"].toArray()) {
            const QJsonObject a = v.toObject();
            TimelineAction act;
            act.step = step(a["step"], "timeline action step");
            if (!parseActionKind(a["kind"].toString().toStdString(), act.kind))
                fail("timeline action kind must be heat, crease, uncrease, pin, unpin, erase, activate or deactivate");
            if (a.contains("amount")) act.amount = number(a["amount"], "timeline action amount");
            if (act.kind == ActionKind::Activate || act.kind == ActionKind::Deactivate) {
                act.solid = std::uint32_t(step(a["solid"], "timeline action solid"));
                if (!w.solid(act.solid)) fail(QString("a timeline action names solid %1, which does not exist").arg(act.solid));
            } else {
                act.region = shape(a["region"].toObject(), "timeline action region");
            }
            w.timeline().actions.push_back(act);
        }
        if (o.contains("length")) w.timeline().length = step(o["length"], "timeline length");
        if (o.contains("clock")) w.setTimelineClock(step(o["clock"], "timeline clock"));
        if (o.contains("playing")) w.setPlaying(boolean(o["playing"], "timeline playing"));
    }

    Params params(const QJsonObject& o) const {
        Params p;
        for (const ParamDef& d : paramTable()) {
            if (!o.contains(d.key)) continue;
            const QJsonValue v = o[d.key];
            const QString what = QString("params.") + d.key;
            switch (d.type) {
            case ParamDef::Type::Number: d.number(p) = number(v, what); break;
            case ParamDef::Type::Integer: d.integer(p) = integer(v, what); break;
            case ParamDef::Type::Switch: d.flag(p) = boolean(v, what); break;
            }
        }
        if (o.contains("spacing") && !parseSpacingKind(o["spacing"].toString().toStdString(), p.spacing))
            fail("params.spacing must be \"lennard_jones\" or \"morse\"");
        if (o.contains("integrator") &&
            !parseIntegratorKind(o["integrator"].toString().toStdString(), p.integrator))
            fail("params.integrator is unknown (explicit_euler, symplectic_euler, velocity_verlet, rk4, implicit_euler)");
        if (o.contains("gravity")) {
            const QJsonArray g = o["gravity"].toArray();
            if (g.size() != 3) fail("params.gravity must be [x, y, z]");
            p.gravity = vec3(g, 0, "params.gravity");
        }
        const auto problems = p.problems();
        if (!problems.empty()) fail("invalid parameter: " + QString::fromStdString(problems.front()));
        return p;
    }

private:
    QString m_name;
};

}  // namespace

QByteArray serializeScene(const World& w) {
    const ParticleSet& s = w.particles();
    QJsonArray id, pos, ori, vel, ang, mass, inertia, heat, flags, scale;
    // spacing factors only when some differ from 1: older readers and plain scenes stay as they were
    const bool scaled = std::any_of(s.scale.begin(), s.scale.end(), [](double x) { return x != 1; });
    for (int i = 0; i < s.size(); ++i) {
        if (scaled) scale.append(s.scale[i]);
        id.append(double(s.id[i]));
        for (int d = 0; d < 3; ++d) {
            pos.append(s.p[i][d]);
            vel.append(s.v[i][d]);
            ang.append(s.omega[i][d]);
        }
        for (double c : {s.q[i].w(), s.q[i].x(), s.q[i].y(), s.q[i].z()}) ori.append(c);
        mass.append(s.mass[i]);
        inertia.append(s.inertia[i]);
        heat.append(s.heat[i]);
        flags.append(int(s.flags[i] & ~ParticleFlag::Carried));   // a tool's carry is not the scene's
    }
    QJsonObject particles{{"count", s.size()},   {"id", id},         {"position", pos},
                          {"orientation", ori},  {"velocity", vel},  {"angular_velocity", ang},
                          {"mass", mass},        {"inertia", inertia}, {"heat", heat},
                          {"flags", flags}};
    if (scaled) particles["scale"] = scale;
    QJsonArray springs;
    for (const Spring& sp : w.springs())   // a spring whose particle is gone does nothing: not written
        if (s.indexOf(sp.id) >= 0)
            springs.append(QJsonObject{{"id", double(sp.id)}, {"anchor", vec(sp.anchor)},
                                   {"stiffness", sp.stiffness}});
    QJsonArray solids;
    for (const Solid& so : w.solids()) solids.append(solidToJson(so, s));
    QJsonObject root{{"format", "surfel-scene"},
                     {"version", kSceneVersion},
                     {"params", paramsToJson(w.params())},
                     {"next_id", double(s.nextId())},
                     {"steps", double(w.stepCount())},   // the phase of the every-N-steps passes
                     {"particles", particles},
                     {"springs", springs},
                     {"solids", solids},
                     {"timeline", timelineToJson(w)}};
    return QJsonDocument(root).toJson(QJsonDocument::Compact);
}

namespace {

/// The factors that restate a version 1 file (absolute units) in the scene's
/// own units, so it steps as it did; at r0 = epsilon = mass = 1 each is 1.
/// The sleep test's torque bound is the one thing a version 1 file cannot
/// keep: it was sleep_force epsilon / r0^2 and is sleep_force epsilon now.
struct FromAbsolute {
    double inertia = 1, spring = 1, attractor = 1, align = 1;
};

/// Restates p in place; returns the factors for what the particles and
/// solids carry.
FromAbsolute restateAbsolute(Params& p) {
    const SceneUnits u = p.units();
    const double area = u.length * u.length, t = u.time;
    p.alphaP *= area / u.energy;
    p.alphaN /= u.energy;
    p.alphaC *= area / u.energy;
    p.dt /= t;
    p.dampingV *= t / u.mass;
    p.dampingW *= t / u.inertia();
    p.inertia /= u.inertia();
    p.gravity /= u.acceleration();
    p.heatDecay /= t;
    p.sleepSpeed *= t;   // they were r0 per unit of absolute time
    p.wakeSpeed *= t;
    return {1 / u.inertia(), area / u.energy, t * t, 1 / u.energy};
}

}  // namespace

World parseScene(const QByteArray& data, const QString& name) {
    Reader rd(name);
    if (data.trimmed().isEmpty()) rd.fail("file is empty");
    QJsonParseError err;
    const QJsonDocument doc = QJsonDocument::fromJson(data, &err);
    if (err.error != QJsonParseError::NoError)
        rd.fail(QString("not valid JSON at byte %1: %2").arg(err.offset).arg(err.errorString()));
    if (!doc.isObject()) rd.fail("top level is not a JSON object");
    const QJsonObject root = doc.object();
    if (root["format"].toString() != "surfel-scene") rd.fail("not a Surfel scene (format must be \"surfel-scene\")");
    const int version = rd.integer(root["version"], "version");
    if (version < 1 || version > kSceneVersion)
        rd.fail(QString("unsupported scene version %1 (this build reads 1 to %2)").arg(version).arg(kSceneVersion));

    Params params = rd.params(root["params"].toObject());
    const FromAbsolute convert = version == 1 ? restateAbsolute(params) : FromAbsolute{};
    if (const auto problems = params.problems(); version == 1 && !problems.empty())
        rd.fail("invalid parameter in this build's units: " + QString::fromStdString(problems.front()));
    World w(params);
    const QJsonObject po = root["particles"].toObject();
    if (!root["particles"].isObject()) rd.fail("particles is missing or not an object");
    const int n = rd.integer(po["count"], "particles.count");
    if (n < 0) rd.fail("particles.count is negative");
    const QJsonArray id = rd.array(po, "id", n), pos = rd.array(po, "position", 3 * qsizetype(n)),
                     ori = rd.array(po, "orientation", 4 * qsizetype(n)),
                     vel = rd.array(po, "velocity", 3 * qsizetype(n)),
                     ang = rd.array(po, "angular_velocity", 3 * qsizetype(n)),
                     mass = rd.array(po, "mass", n), inertia = rd.array(po, "inertia", n),
                     heat = rd.array(po, "heat", n), flags = rd.array(po, "flags", n);
    const QJsonArray scale = po.contains("scale") ? rd.array(po, "scale", n) : QJsonArray();
    ParticleSet& s = w.particles();
    for (int i = 0; i < n; ++i) {
        const QString at = QString("particle %1").arg(i);
        ParticleInit init;
        init.p = rd.vec3(pos, i, at + " position");
        if (init.p.cwiseAbs().maxCoeff() > kMaxCoordinate) rd.fail(at + " position is too far from the origin");
        init.v = rd.vec3(vel, i, at + " velocity");
        init.omega = rd.vec3(ang, i, at + " angular velocity");
        double qc[4];
        for (int d = 0; d < 4; ++d) qc[d] = rd.number(ori[4 * i + d], at + " orientation");
        init.q = Quat(qc[0], qc[1], qc[2], qc[3]);
        if (!(init.q.norm() >= 1e-6) || !std::isfinite(init.q.norm()))
            rd.fail(at + " orientation is not a rotation (zero or overflowing quaternion)");
        // stored as a rotation, so the scene writes back to a fixed point (found by
        // fuzz_scene: a quaternion of norm just above the limit read back below it);
        // unit ones are kept bit for bit
        if (std::abs(init.q.norm() - 1) >= 1e-12) init.q.normalize();
        init.mass = rd.number(mass[i], at + " mass");
        init.inertia = rd.number(inertia[i], at + " inertia");
        if (init.mass <= 0 || init.inertia <= 0) rd.fail(at + " mass and inertia must be positive");
        init.inertia = rd.restated(init.inertia, convert.inertia, at + " inertia");
        init.heat = rd.number(heat[i], at + " heat");
        if (!scale.isEmpty()) {
            init.scale = rd.number(scale[i], at + " scale");
            if (!(init.scale >= 0.05 && init.scale <= 20)) rd.fail(at + " scale must lie in [0.05, 20]");
        }
        const int f = rd.integer(flags[i], at + " flags");
        if (f < 0 || f > 15) rd.fail(at + " flags must lie in 0..15");
        init.flags = std::uint8_t(f);
        const double pid = rd.number(id[i], at + " id");
        if (pid < 1 || pid != std::floor(pid) || pid > kMaxExactInteger) rd.fail(at + " id must be a positive integer");
        if (!s.add(init, ParticleId(pid))) rd.fail(QString("%1 id %2 is used twice").arg(at).arg(pid, 0, 'f', 0));
    }
    if (root.contains("next_id")) {
        const double next = rd.number(root["next_id"], "next_id");
        if (next > kMaxExactInteger) rd.fail("next_id is too large");
        if (next > double(s.nextId())) s.setNextId(ParticleId(next));
    }
    // the step counter sets when the creation and crowding passes run: without
    // it a reloaded world would run them out of phase with the one saved
    if (root.contains("steps")) w.setStepCount(rd.step(root["steps"], "steps"));
    for (const QJsonValue v : root["springs"].toArray()) {
        const QJsonObject o = v.toObject();
        Spring sp;
        sp.id = ParticleId(rd.number(o["id"], "spring id"));
        const QJsonArray a = o["anchor"].toArray();
        if (a.size() != 3) rd.fail("spring anchor must be [x, y, z]");
        sp.anchor = rd.vec3(a, 0, "spring anchor");
        sp.stiffness = rd.restated(rd.number(o["stiffness"], "spring stiffness"), convert.spring, "spring stiffness");
        if (s.indexOf(sp.id) < 0) rd.fail("a spring names a particle that does not exist");
        w.springs().push_back(sp);
    }
    for (const QJsonValue v : root["solids"].toArray()) {
        Solid so = rd.solid(v.toObject(), "solid");
        so.stiffness = rd.restated(so.stiffness, convert.attractor, "solid stiffness");
        so.align = rd.restated(so.align, convert.align, "solid align");
        if (w.solid(so.id)) rd.fail(QString("solid id %1 is used twice").arg(so.id));
        for (ParticleId pid : so.held)
            if (s.indexOf(pid) < 0) rd.fail(QString("solid %1 holds particle %2, which does not exist").arg(so.id).arg(pid));
        w.addSolid(so);
    }
    if (root.contains("timeline")) rd.timeline(root["timeline"].toObject(), w);
    w.touch();
    return w;
}

World loadScene(const QString& path) {
    // JSON text has no NUL byte: a binary file (or a sparse one of gigabytes)
    // is named as such from its first bytes, before it is read whole
    auto refuseBinary = [&path](const QByteArray& data) {
        const qsizetype nul = data.indexOf('\0');
        if (nul >= 0)
            throw SceneError(QString("%1: not a Surfel scene: binary data (a NUL byte at byte %2)").arg(path).arg(nul).toStdString());
    };
    if (path.startsWith(':')) {   // a scene embedded in the executable (Qt's resources): no file to check
        QFile f(path);
        if (!f.open(QIODevice::ReadOnly)) throw SceneError((path + ": no such embedded scene").toStdString());
        return parseScene(f.readAll(), path);
    }
    QByteArray data;
    try {
        const qint64 limit = physicalMemory() / 4;
        checkInput(path, limit, "scene");
        QFile head(path);
        if (head.open(QIODevice::ReadOnly)) refuseBinary(head.read(1 << 16));
        data = readBounded(path, limit, "scene");
    } catch (const SceneError&) {
        throw;
    } catch (const FileError& e) {
        throw SceneError(e.what());
    }
    refuseBinary(data);
    return parseScene(data, path);
}

void saveSceneData(const QByteArray& data, const QString& path) {
    try {
        writeFileAtomically(path, data);
    } catch (const FileError& e) {
        throw SceneError(e.what());
    }
}

void saveScene(const World& w, const QString& path) {
    try {
        StagedWrite staged(path);   // the path is checked before the work of serializing
        staged.stage(staged.target()).write(serializeScene(w));
        staged.commit();
    } catch (const FileError& e) {
        throw SceneError(e.what());
    }
}

}  // namespace surfel::model::io
