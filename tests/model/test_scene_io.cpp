// SPDX-License-Identifier: GPL-3.0-or-later
// Scene files: exact round trips and clear errors for bad input.
#include "test_util.h"

#include "model/io/scene_file.h"
#include "model/scenes/generators.h"

#include <QTemporaryDir>
#include <QtTest>

using namespace surfel::model;
using namespace surfel::test;

namespace {

World richScene() {
    World w = scenes::sphere(200);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    ParticleSet& s = w.particles();
    for (int i = 0; i < s.size(); ++i) {
        s.p[i] += 1e-3 * Vec3(u(rng), u(rng), u(rng));
        s.v[i] = Vec3(u(rng), u(rng), u(rng)) / 3;
        s.omega[i] = Vec3(u(rng), u(rng), u(rng)) / 7;
        s.q[i] = randomRotation(rng);
        s.heat[i] = 0.5 + 0.5 * u(rng);
        s.flags[i] = std::uint8_t(i % 8);
        s.mass[i] = 1 + 0.1 * u(rng);
    }
    w.remove(s.id[10]);   // ids with a gap
    Params p = w.params();
    p.spacing = SpacingKind::Morse;
    p.integrator = IntegratorKind::VelocityVerlet;
    p.gravity = Vec3(0, -9.81, 0.1);
    p.psiB = 0.4321;
    w.setParams(p);
    w.springs().push_back({w.particles().id[3], Vec3(1, 2, 3), 4.5});
    p = w.params();
    p.stretchEvery = 7;
    p.crowdEvery = 3;
    p.stretchRule.dMin = 1.7;
    p.growRule.thetaMax = 170;
    p.heatGating = true;
    p.heatDecay = 0.25;
    p.orientCutoff = 1.4;
    w.setParams(p);
    // one solid of every shape and role, a mesh among them
    Solid box;
    box.shape = SolidShape::Box;
    box.role = SolidRole::Mover;
    box.size = Vec3(1, 2, 3);
    box.frame = randomRotation(rng);
    box.name = "carrier";
    const std::uint32_t boxId = w.addSolid(box);
    Solid ball;
    ball.role = SolidRole::Attractor;
    ball.position = Vec3(0.5, 0.25, -3);
    ball.heat = 2;
    ball.active = false;
    w.addSolid(ball);
    Solid tet;
    tet.shape = SolidShape::Mesh;
    tet.role = SolidRole::Eraser;
    tet.mesh = std::make_shared<TriangleMesh>(std::vector<Vec3>{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)},
                                              std::vector<Eigen::Vector3i>{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
    tet.position = Vec3(9, 9, 9);
    w.addSolid(tet);
    Solid needle;   // an arc of a torus, turned, clear of the particles
    needle.shape = SolidShape::Torus;
    needle.position = Vec3(0, 0, 12);
    needle.size = Vec3(4, 0.75, 2.5);
    needle.frame = randomRotation(rng);
    needle.friction = 0.5;
    needle.traps = false;   // squeezes out what it pinches
    w.addSolid(needle);
    w.timeline().keys.push_back({boxId, 5, Vec3(1, 1, 1), randomRotation(rng)});
    w.timeline().keys.push_back({boxId, 50, Vec3(2, 1, 1), Quat::Identity()});
    TimelineAction heat;
    heat.step = 9;
    heat.amount = 0.75;
    heat.region = ball;
    w.timeline().actions.push_back(heat);
    TimelineAction off;
    off.kind = ActionKind::Deactivate;
    off.solid = boxId;
    off.step = 51;
    w.timeline().actions.push_back(off);
    w.timeline().length = 80;
    w.setPlaying(true);
    return w;
}

QByteArray mutated(const QByteArray& json, const QByteArray& from, const QByteArray& to) {
    QByteArray s = json;
    const int at = s.indexOf(from);
    if (at < 0) qFatal("fixture text not found: %s", from.constData());
    return s.replace(at, from.size(), to);
}

QByteArray tiny() {
    return R"({"format":"surfel-scene","version":1,"params":{"r0":1},"particles":{"count":1,"id":[1],)"
           R"("position":[0,0,0],"orientation":[1,0,0,0],"velocity":[0,0,0],"angular_velocity":[0,0,0],)"
           R"("mass":[1],"inertia":[0.1],"heat":[0],"flags":[0]}})";
}

}  // namespace

class TestSceneIo : public QObject {
    Q_OBJECT
private slots:
    void roundTripIsExact();
    void saveIsAtomicAndLoadable();
    void deletedParticlesLeaveNoDanglingReferences();
    void reloadedWorldRunsItsPassesInPhase();
    void versionOneFilesStepAsBefore();
    void badInputNamesFileAndProblem_data();
    void badInputNamesFileAndProblem();
    void missingFile();
};

void TestSceneIo::roundTripIsExact() {
    const World w = richScene();
    const QByteArray a = io::serializeScene(w);
    const World back = io::parseScene(a, "memory");
    QCOMPARE(io::serializeScene(back), a);
    const ParticleSet &s = w.particles(), &t = back.particles();
    QCOMPARE(t.id, s.id);
    for (int i = 0; i < s.size(); ++i) {
        QVERIFY(t.p[i] == s.p[i]);
        QVERIFY(t.q[i].coeffs() == s.q[i].coeffs());
        QVERIFY(t.v[i] == s.v[i] && t.omega[i] == s.omega[i]);
        QCOMPARE(t.mass[i], s.mass[i]);
        QCOMPARE(t.heat[i], s.heat[i]);
        QCOMPARE(t.flags[i], s.flags[i]);
    }
    QCOMPARE(t.nextId(), s.nextId());
    // a tool's carry (the Weld tool's piece in flight) is not written: a
    // scene saved mid-drag loads with the piece interacting as before
    World carried = w;
    for (std::uint8_t& f : carried.particles().flags) f |= ParticleFlag::Carried;
    QCOMPARE(io::serializeScene(carried), a);
    QCOMPARE(back.params().psiB, 0.4321);
    QVERIFY(back.params().spacing == SpacingKind::Morse);
    QVERIFY(back.params().integrator == IntegratorKind::VelocityVerlet);
    QVERIFY(back.params().gravity == w.params().gravity);
    QCOMPARE(back.springs().size(), std::size_t(1));
    QCOMPARE(back.solids().size(), std::size_t(4));
    QVERIFY(back.solids()[3].shape == SolidShape::Torus);
    QVERIFY(back.solids()[3].size == Vec3(4, 0.75, 2.5));
    QCOMPARE(back.solids()[0].name, std::string("carrier"));
    QVERIFY(back.solids()[0].frame.coeffs() == w.solids()[0].frame.coeffs());
    QCOMPARE(back.solids()[2].mesh->triangles().size(), std::size_t(4));
    QVERIFY(!back.solids()[1].active);
    QVERIFY(back.solids()[0].traps && !back.solids()[3].traps);
    QCOMPARE(back.timeline().keys.size(), std::size_t(2));
    QCOMPARE(back.timeline().actions.size(), std::size_t(2));
    QCOMPARE(back.timeline().end(), std::uint64_t(80));
    QVERIFY(back.playing());
    QCOMPARE(back.params().stretchEvery, 7);
    QCOMPARE(back.params().orientCutoff, 1.4);
    QVERIFY(back.params().heatGating);
    // the same dynamics afterwards
    World x = w, y = back;
    for (int k = 0; k < 5; ++k) { x.step(); y.step(); }
    QCOMPARE(io::serializeScene(x), io::serializeScene(y));
}

// A mover holding particles and a spring on a particle, then those particles
// deleted (trapped, crowded, erased in a real scene): the saved file must load.
// Found on the handle's fold, where a crowded particle in the hand's grip made
// the world unsaveable ("solid 1 holds particle 621, which does not exist").
void TestSceneIo::deletedParticlesLeaveNoDanglingReferences() {
    World w = scenes::sphere(200);
    Solid hand;
    hand.shape = SolidShape::Sphere;
    hand.role = SolidRole::Mover;
    hand.size = Vec3(20, 20, 20);   // holds them all
    const std::uint32_t id = w.addSolid(hand);
    w.placeSolid(id, Vec3(0.1, 0, 0), Quat::Identity());   // its first move grabs what is inside
    const std::size_t held = w.solid(id)->held.size();
    QCOMPARE(held, std::size_t(w.particles().size()));
    const ParticleId gone = w.particles().id[7], kept = w.particles().id[8];
    w.springs().push_back({gone, Vec3::Zero(), 2});
    w.springs().push_back({kept, Vec3::Zero(), 3});
    QVERIFY(w.remove(gone));
    const World back = io::parseScene(io::serializeScene(w), "memory");
    QCOMPARE(back.particles().size(), w.particles().size());
    QCOMPARE(back.solid(id)->held.size(), held - 1);
    QCOMPARE(back.springs().size(), std::size_t(1));
    QCOMPARE(back.springs()[0].id, kept);
}

// The creation and crowding passes run every N steps of the world's counter.
// A still ball cutting the relaxed sphere makes them fire (it crowds and
// opens the shell); the reloaded world must run them at the same steps as
// the one saved. Before the counter was saved, after one step the copy held
// 201 particles and the reloaded world 199.
void TestSceneIo::reloadedWorldRunsItsPassesInPhase() {
    World w = richScene();
    QVERIFY(w.stepCount() > 0);   // the sphere generator relaxes its shell
    Solid ball;   // a still ball shaper at the origin, cutting the shell
    ball.size = Vec3(4.6, 4.6, 4.6);   // the shell's radius is 4.2
    w.addSolid(ball);
    World x = w, y = io::parseScene(io::serializeScene(w), "memory");
    QCOMPARE(y.stepCount(), w.stepCount());
    for (int k = 0; k < 7; ++k) {   // a whole period of either pass
        x.step();
        y.step();
    }
    QCOMPARE(io::serializeScene(y), io::serializeScene(x));
    QVERIFY(x.createdCount() + x.deletedCount() > 0);   // the passes did act
}

void TestSceneIo::saveIsAtomicAndLoadable() {
    QTemporaryDir dir;
    const QString path = dir.filePath("scene.surfel");
    const World w = richScene();
    io::saveScene(w, path);
    QCOMPARE(io::serializeScene(io::loadScene(path)), io::serializeScene(w));
    // a failed save (directory missing) throws and names the file
    try {
        io::saveScene(w, dir.filePath("no/such/dir/x.surfel"));
        QFAIL("expected an error");
    } catch (const io::SceneError& e) {
        QVERIFY(QString(e.what()).contains("x.surfel"));
    }
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"scene.surfel"});   // no temp files left
}

void TestSceneIo::badInputNamesFileAndProblem_data() {
    QTest::addColumn<QByteArray>("data");
    QTest::addColumn<QString>("problem");
    const QByteArray ok = tiny();
    QVERIFY(io::parseScene(ok, "ok").particles().size() == 1);
    QTest::newRow("empty") << QByteArray() << "empty";
    QTest::newRow("garbage") << QByteArray("\x01\x02garbage{") << "not valid JSON";
    QTest::newRow("truncated") << ok.left(ok.size() / 2) << "not valid JSON";
    QTest::newRow("array") << QByteArray("[1,2]") << "not a JSON object";
    QTest::newRow("wrong format") << mutated(ok, "surfel-scene", "other") << "not a Surfel scene";
    QTest::newRow("newer version") << mutated(ok, "\"version\":1", "\"version\":99") << "unsupported scene version 99";
    QTest::newRow("negative r0") << mutated(ok, "\"r0\":1", "\"r0\":-1") << "r0";
    QTest::newRow("b > a") << mutated(ok, "\"r0\":1", "\"r0\":1,\"psi_b\":2") << "b < a";
    QTest::newRow("dt zero") << mutated(ok, "\"r0\":1", "\"r0\":1,\"dt\":0") << "dt";
    QTest::newRow("null coordinate") << mutated(ok, "\"position\":[0,0,0]", "\"position\":[0,null,0]") << "must be a number";
    QTest::newRow("huge coordinate") << mutated(ok, "\"position\":[0,0,0]", "\"position\":[0,1e200,0]") << "too far";
    QTest::newRow("short array") << mutated(ok, "\"position\":[0,0,0]", "\"position\":[0,0]") << "expected 3";
    QTest::newRow("zero mass") << mutated(ok, "\"mass\":[1]", "\"mass\":[0]") << "mass";
    QTest::newRow("zero quaternion") << mutated(ok, "[1,0,0,0]", "[0,0,0,0]") << "orientation";
    QTest::newRow("bad flags") << mutated(ok, "\"flags\":[0]", "\"flags\":[99]") << "flags";
    QTest::newRow("bad id") << mutated(ok, "\"id\":[1]", "\"id\":[-4]") << "id";
    QTest::newRow("count mismatch") << mutated(ok, "\"count\":1", "\"count\":2") << "expected 2";
    const QByteArray solid = mutated(ok, "\"flags\":[0]}", "\"flags\":[0]},\"solids\":[{\"id\":1,\"shape\":\"sphere\","
                                     "\"role\":\"shaper\",\"position\":[0,0,0],\"size\":[1,1,1]}]");
    QVERIFY(io::parseScene(solid, "ok").solids().size() == 1);
    QTest::newRow("unknown shape") << mutated(solid, "\"sphere\"", "\"blob\"") << "shape must be";
    QTest::newRow("unknown role") << mutated(solid, "\"shaper\"", "\"painter\"") << "role must be";
    QTest::newRow("negative radius") << mutated(solid, "\"size\":[1,1,1]", "\"size\":[-1,1,1]") << "positive sizes";
    QTest::newRow("mesh without triangles") << mutated(solid, "\"sphere\"", "\"mesh\"") << "mesh needs";
    QTest::newRow("mesh index out of range")
        << mutated(solid, "\"sphere\"", "\"mesh\",\"mesh\":{\"vertices\":[0,0,0,1,0,0,0,1,0],\"triangles\":[0,1,7]}")
        << "out of range";
    QTest::newRow("key names a missing solid")
        << mutated(solid, "]}]", "]}],\"timeline\":{\"keys\":[{\"solid\":5,\"step\":0,\"position\":[0,0,0]}]}")
        << "solid 5";
    QTest::newRow("unknown action")
        << mutated(solid, "]}]", "]}],\"timeline\":{\"actions\":[{\"step\":0,\"kind\":\"explode\"}]}")
        << "action kind";
    QTest::newRow("negative step")
        << mutated(solid, "]}]", "]}],\"timeline\":{\"keys\":[{\"solid\":1,\"step\":-3,\"position\":[0,0,0]}]}")
        << "non-negative integer";
    QTest::newRow("unknown integrator") << mutated(ok, "\"r0\":1", "\"r0\":1,\"integrator\":\"magic\"") << "integrator";
}

void TestSceneIo::badInputNamesFileAndProblem() {
    QFETCH(QByteArray, data);
    QFETCH(QString, problem);
    try {
        io::parseScene(data, "bad.surfel");
        QFAIL("accepted bad input");
    } catch (const io::SceneError& e) {
        const QString msg = e.what();
        QVERIFY2(msg.startsWith("bad.surfel: "), qPrintable(msg));
        QVERIFY2(msg.contains(problem), qPrintable(msg));
        QVERIFY(!msg.contains('\n'));
    }
}

void TestSceneIo::missingFile() {
    try {
        io::loadScene("/nonexistent/scene.surfel");
        QFAIL("expected an error");
    } catch (const io::SceneError& e) {
        QCOMPARE(QString(e.what()), QString("/nonexistent/scene.surfel: no such file"));
    }
}

// A version 1 file held absolute units. Read now, its numbers are restated
// in the scene's own units (tau = r0 sqrt(m / epsilon) = 4 here), and the
// world it gives steps exactly as the file's absolute numbers say: the step
// is 0.08 of absolute time, the bending weights what they were per length^2.
void TestSceneIo::versionOneFilesStepAsBefore() {
    Params p;
    p.r0 = 2;
    p.mass = 4;   // tau = 2 sqrt(4 / 1) = 4
    World w = scenes::hexSheet(50, p);
    w.springs().push_back({w.particles().id[3], Vec3(0, 0, 1), 1});
    QJsonObject root = QJsonDocument::fromJson(io::serializeScene(w)).object();
    QJsonObject prm = root["params"].toObject();
    prm["dt"] = 0.08;
    prm["alpha_p"] = 8.0;       // energy alpha_p (n . r)^2 with r in absolute length
    prm["damping_v"] = 2.0;     // force per speed, absolute
    prm["inertia"] = 1.6;       // absolute mass length^2
    prm["heat_decay"] = 2.0;    // absolute time
    root["params"] = prm;
    QJsonObject particles = root["particles"].toObject();
    QJsonArray inertia;
    for (int i = 0; i < w.particles().size(); ++i) inertia.append(1.6);
    particles["inertia"] = inertia;
    root["particles"] = particles;
    root["version"] = 1;
    const World v1 = io::parseScene(QJsonDocument(root).toJson(), "v1.surfel");
    const Params& q = v1.params();
    QCOMPARE(q.dt, 0.02);               // 0.08 / tau
    QCOMPARE(q.alphaP, 8.0 * 4 / 1);    // times r0^2 / epsilon
    QCOMPARE(q.dampingV, 2.0 * 4 / 4);  // times tau / m
    QCOMPARE(q.inertia, 1.6 / 16);      // over m r0^2
    QCOMPARE(v1.particles().inertia[0], 0.1);
    QCOMPARE(q.heatDecay, 0.5);
    QCOMPARE(v1.springs()[0].stiffness, 4.0);   // times r0^2 / epsilon
    QCOMPARE(v1.timeStep(), 0.08);
    // and it saves as version 2 with the restated numbers, which read back the same
    const World again = io::parseScene(io::serializeScene(v1), "v2.surfel");
    QCOMPARE(again.params().dt, 0.02);
    QCOMPARE(QJsonDocument::fromJson(io::serializeScene(v1)).object()["version"].toInt(), io::kSceneVersion);

    // a number the restating takes past the range of numbers is refused with
    // the reason: a spring of stiffness 1e308 at r0 = 2 read as infinite and
    // was saved as no number at all (found by fuzz_scene)
    QJsonArray springs = root["springs"].toArray();
    QJsonObject spring = springs[0].toObject();
    spring["stiffness"] = 1e308;
    springs[0] = spring;
    root["springs"] = springs;
    try {
        io::parseScene(QJsonDocument(root).toJson(), "v1.surfel");
        QFAIL("expected an error");
    } catch (const io::SceneError& e) {
        QCOMPARE(QString(e.what()), QString("v1.surfel: spring stiffness is out of range in this build's units"));
    }
}

QTEST_GUILESS_MAIN(TestSceneIo)
#include "test_scene_io.moc"
