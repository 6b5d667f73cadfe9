// SPDX-License-Identifier: GPL-3.0-or-later
#include "scene_file.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSaveFile>
#include <cmath>
#include <functional>

namespace surfel::model::io {

namespace {

constexpr double kMaxCoordinate = 1e12;    // beyond this the grid and float export break
constexpr double kMaxExactInteger = 9007199254740992.0;   // 2^53

QJsonArray vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

/// Names and accessors of the numeric parameters, one table for both directions.
struct NumberField {
    const char* key;
    std::function<double&(Params&)> ref;
};

const std::vector<NumberField>& numberFields() {
    static const std::vector<NumberField> fields = {
        {"r0", [](Params& p) -> double& { return p.r0; }},
        {"epsilon", [](Params& p) -> double& { return p.epsilon; }},
        {"morse_alpha", [](Params& p) -> double& { return p.morseAlpha; }},
        {"lj_cap", [](Params& p) -> double& { return p.ljCap; }},
        {"alpha_lj", [](Params& p) -> double& { return p.alphaLJ; }},
        {"alpha_p", [](Params& p) -> double& { return p.alphaP; }},
        {"alpha_n", [](Params& p) -> double& { return p.alphaN; }},
        {"alpha_c", [](Params& p) -> double& { return p.alphaC; }},
        {"psi_k", [](Params& p) -> double& { return p.psiK; }},
        {"psi_a", [](Params& p) -> double& { return p.psiA; }},
        {"psi_b", [](Params& p) -> double& { return p.psiB; }},
        {"cutoff", [](Params& p) -> double& { return p.cutoff; }},
        {"cutoff_start", [](Params& p) -> double& { return p.cutoffStart; }},
        {"skin", [](Params& p) -> double& { return p.skin; }},
        {"dt", [](Params& p) -> double& { return p.dt; }},
        {"damping_v", [](Params& p) -> double& { return p.dampingV; }},
        {"damping_w", [](Params& p) -> double& { return p.dampingW; }},
        {"mass", [](Params& p) -> double& { return p.mass; }},
        {"inertia", [](Params& p) -> double& { return p.inertia; }},
        {"max_step", [](Params& p) -> double& { return p.maxStep; }},
    };
    return fields;
}

QJsonObject paramsToJson(const Params& in) {
    Params p = in;
    QJsonObject o;
    for (const auto& f : numberFields()) o[f.key] = f.ref(p);
    o["spacing"] = toString(p.spacing);
    o["integrator"] = toString(p.integrator);
    o["lj_n"] = p.ljN;
    o["lj_m"] = p.ljM;
    o["anisotropic"] = p.anisotropic;
    o["gravity"] = vec(p.gravity);
    o["threads"] = p.threads;
    return o;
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

    Params params(const QJsonObject& o) const {
        Params p;
        for (const auto& f : numberFields())
            if (o.contains(f.key)) f.ref(p) = number(o[f.key], QString("params.") + f.key);
        if (o.contains("spacing") && !parseSpacingKind(o["spacing"].toString().toStdString(), p.spacing))
            fail("params.spacing must be \"lennard_jones\" or \"morse\"");
        if (o.contains("integrator") &&
            !parseIntegratorKind(o["integrator"].toString().toStdString(), p.integrator))
            fail("params.integrator is unknown (explicit_euler, symplectic_euler, velocity_verlet, rk4)");
        if (o.contains("lj_n")) p.ljN = integer(o["lj_n"], "params.lj_n");
        if (o.contains("lj_m")) p.ljM = integer(o["lj_m"], "params.lj_m");
        if (o.contains("threads")) p.threads = integer(o["threads"], "params.threads");
        if (o.contains("anisotropic")) {
            if (!o["anisotropic"].isBool()) fail("params.anisotropic must be true or false");
            p.anisotropic = o["anisotropic"].toBool();
        }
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
    QJsonArray id, pos, ori, vel, ang, mass, inertia, heat, flags;
    for (int i = 0; i < s.size(); ++i) {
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
        flags.append(int(s.flags[i]));
    }
    QJsonObject particles{{"count", s.size()},   {"id", id},         {"position", pos},
                          {"orientation", ori},  {"velocity", vel},  {"angular_velocity", ang},
                          {"mass", mass},        {"inertia", inertia}, {"heat", heat},
                          {"flags", flags}};
    QJsonArray springs;
    for (const Spring& sp : w.springs())
        springs.append(QJsonObject{{"id", double(sp.id)}, {"anchor", vec(sp.anchor)},
                                   {"stiffness", sp.stiffness}});
    QJsonObject root{{"format", "surfel-scene"},
                     {"version", kSceneVersion},
                     {"params", paramsToJson(w.params())},
                     {"next_id", double(s.nextId())},
                     {"particles", particles},
                     {"springs", springs},
                     {"solids", QJsonArray()}};
    return QJsonDocument(root).toJson(QJsonDocument::Compact);
}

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

    World w(rd.params(root["params"].toObject()));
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
        if (init.q.norm() < 1e-6) rd.fail(at + " orientation is not a rotation (zero quaternion)");
        init.mass = rd.number(mass[i], at + " mass");
        init.inertia = rd.number(inertia[i], at + " inertia");
        if (init.mass <= 0 || init.inertia <= 0) rd.fail(at + " mass and inertia must be positive");
        init.heat = rd.number(heat[i], at + " heat");
        const int f = rd.integer(flags[i], at + " flags");
        if (f < 0 || f > 7) rd.fail(at + " flags must lie in 0..7");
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
    for (const QJsonValue v : root["springs"].toArray()) {
        const QJsonObject o = v.toObject();
        Spring sp;
        sp.id = ParticleId(rd.number(o["id"], "spring id"));
        const QJsonArray a = o["anchor"].toArray();
        if (a.size() != 3) rd.fail("spring anchor must be [x, y, z]");
        sp.anchor = rd.vec3(a, 0, "spring anchor");
        sp.stiffness = rd.number(o["stiffness"], "spring stiffness");
        if (s.indexOf(sp.id) < 0) rd.fail("a spring names a particle that does not exist");
        w.springs().push_back(sp);
    }
    w.touch();
    return w;
}

World loadScene(const QString& path) {
    QFile f(path);
    if (!f.exists()) throw SceneError((path + ": no such file").toStdString());
    if (!f.open(QIODevice::ReadOnly))
        throw SceneError((path + ": cannot open: " + f.errorString()).toStdString());
    return parseScene(f.readAll(), path);
}

void saveScene(const World& w, const QString& path) {
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        throw SceneError((path + ": cannot write: " + f.errorString()).toStdString());
    const QByteArray data = serializeScene(w);
    if (f.write(data) != data.size() || !f.commit())
        throw SceneError((path + ": saving failed: " + f.errorString()).toStdString());
}

}  // namespace surfel::model::io
