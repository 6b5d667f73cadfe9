// SPDX-License-Identifier: GPL-3.0-or-later
#include "jobs.h"

#include "model/fit.h"
#include "model/io/mesh_io.h"
#include "model/triangulate.h"

#include <QApplication>
#include <QFileDialog>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QPointer>
#include <QProgressDialog>
#include <QtConcurrent>
#include <algorithm>

namespace surfel::app {

using namespace surfel::model;

Jobs::Jobs(Host host, QObject* parent) : QObject(parent), m_host(std::move(host)) {}

void Jobs::exportMesh() {
    const QString path =
        QFileDialog::getSaveFileName(m_host.window, "Export mesh", {}, "Meshes (*.obj *.ply *.stl *.glb *.gltf *.dae *.3mf)");
    if (!path.isEmpty()) exportMeshTo(path);
}

void Jobs::exportMeshTo(const QString& path) {
    // triangulating and writing a big scene takes seconds: off the GUI thread.
    // Cancel is honoured between the stages: once writing has begun it runs to
    // the end, and the staged write keeps any old file whole either way.
    try {
        io::checkOutput(path);   // a read-only file or a folder there: said now, not after the triangulation
    } catch (const io::FileError& e) {
        m_host.error(QString::fromStdString(e.what()));
        emit exportFinished(QString::fromStdString(e.what()));
        return;
    }
    const World w = m_host.document()->worldNow();
    auto cancelled = std::make_shared<std::atomic<bool>>(false);
    auto* watcher = new QFutureWatcher<QString>(this);
    auto* progress =
        new QProgressDialog("Exporting " + QFileInfo(path).fileName() + "…", "Cancel", 0, 0, m_host.window);
    progress->setObjectName("exportProgress");
    progress->setMinimumDuration(500);
    connect(progress, &QProgressDialog::canceled, this, [cancelled] { *cancelled = true; });
    connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, progress, path] {
        progress->deleteLater();
        const QString error = watcher->result();
        watcher->deleteLater();
        if (error.isEmpty()) m_host.message("Exported " + path, 4000);
        else if (error == "cancelled") m_host.message("Export of " + path + " cancelled", 4000);
        else m_host.error(error);
        emit exportFinished(error);
    });
    m_cancelExport = cancelled;
    watcher->setFuture(QtConcurrent::run([w, path, cancelled]() -> QString {
        try {
            if (*cancelled) return "cancelled";
            const Mesh m = triangulate(w);
            if (*cancelled) return "cancelled";
            io::exportMesh(m, path);
            return {};
        } catch (const io::MeshError& e) {
            return QString::fromStdString(e.what());
        }
    }));
}

void Jobs::importPoints() {
    const QString path =
        QFileDialog::getOpenFileName(m_host.window, "Import points", {}, "Point sets (*.xyz *.txt *.pwn *.xyzn *.xyzrgb *.ply *.off *.obj *.stl)");
    if (!path.isEmpty()) importPointsFrom(path);
}

bool Jobs::importPointsFrom(const QString& path) {
    Mesh pts;
    try {
        pts = io::importPoints(path);
    } catch (const io::MeshError& e) {
        m_host.error(QString::fromStdString(e.what()));
        return false;
    }
    if (pts.vertices.empty()) {
        m_host.error(path + ": the file holds no points");
        return false;
    }
    // markers: fixed, unoriented particles, so the points show and stay put
    auto ids = std::make_shared<std::vector<ParticleId>>();
    Document* doc = m_host.document();
    doc->commit("Import points", [pts, ids](World& w) {
        for (const Vec3& v : pts.vertices) {
            ParticleInit init;
            init.p = v;
            init.flags = ParticleFlag::Fixed | ParticleFlag::Unoriented;
            ids->push_back(w.add(init));
        }
    });
    doc->sync();
    m_points = pts.vertices;
    m_pointMarkers = *ids;
    m_pointsPath = path;
    m_host.message(QString("Imported %1 points from %2; Surface > Fit to Points makes a surface of them")
                       .arg(pts.vertices.size()).arg(path), 6000);
    return true;
}

bool Jobs::markersShown(const World& now) const {
    return std::any_of(m_pointMarkers.begin(), m_pointMarkers.end(),
                       [&](ParticleId id) { return now.particles().indexOf(id) >= 0; });
}

void Jobs::fitPoints() {
    if (m_points.empty()) {
        m_host.error("Fit to Points: import a point set first (File > Import Points)");
        emit fitFinished("no points");
        return;
    }
    // the markers show what will be fitted: gone (Import Points undone, or
    // the markers deleted) means nothing to fit
    const World now = m_host.document()->worldNow();
    if (!markersShown(now)) {
        m_host.error("Fit to Points: the imported points are no longer in the scene; import them again (File > Import Points)");
        emit fitFinished("no points");
        return;
    }
    // fitting 10k points takes seconds: off the GUI thread, reporting its
    // stage; Cancel is checked at every report and leaves the world alone
    auto cancelled = std::make_shared<std::atomic<bool>>(false);
    auto result = std::make_shared<FitResult>();
    auto* watcher = new QFutureWatcher<QString>(this);
    auto* progress =
        new QProgressDialog("Fitting " + QString::number(m_points.size()) + " points…", "Cancel", 0, 100, m_host.window);
    progress->setObjectName("fitProgress");
    progress->setMinimumDuration(300);
    connect(progress, &QProgressDialog::canceled, this, [cancelled] { *cancelled = true; });
    QPointer<QProgressDialog> guard(progress);
    // A world has one spacing: beside other particles the fit takes theirs;
    // on its own it takes the points' (and the world adopts it).
    FitOptions fo;
    const bool alone = now.particles().size() <= int(m_pointMarkers.size());
    if (!alone) fo.spacing = now.params().r0;
    fo.progress = [cancelled, guard](const std::string& stage, double fraction) {
        QMetaObject::invokeMethod(qApp, [guard, stage, fraction] {
            if (!guard) return;
            guard->setLabelText(QString::fromStdString("Fit: " + stage + "…"));
            guard->setValue(int(100 * std::clamp(fraction, 0.0, 0.99)));
        }, Qt::QueuedConnection);
        return !*cancelled;
    };
    connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, progress, result, alone] {
        progress->deleteLater();
        const QString error = watcher->result();
        watcher->deleteLater();
        fitDone(error, *result, alone);
    });
    m_cancelFit = cancelled;
    const std::vector<Vec3> points = m_points;
    const QString path = m_pointsPath;
    watcher->setFuture(QtConcurrent::run([points, path, fo, result]() -> QString {
        try {
            *result = fit(points, fo);
            return result->cancelled ? QString("cancelled") : QString();
        } catch (const FitError& e) {
            return path + ": " + QString::fromStdString(e.what());
        }
    }));
}

// On the GUI thread, once the fit has ended: its surface replaces the markers.
void Jobs::fitDone(const QString& error, const FitResult& result, bool alone) {
    m_cancelFit.reset();
    if (error.isEmpty()) {
        const std::vector<ParticleId> markers = m_pointMarkers;
        const World fitted = result.world;
        m_host.document()->commit("Fit to points", [markers, fitted, alone](World& w) {
            for (ParticleId id : markers) w.remove(id);
            if (alone) {
                Params p = fitted.params();
                p.threads = w.params().threads;   // the editor's thread choice stays
                w.setParams(p);
            }
            const ParticleSet& s = fitted.particles();
            for (int i = 0; i < s.size(); ++i) w.add(s.get(i));
        }, true);
        m_pointMarkers.clear();
        m_points.clear();
        const TopologyReport& t = result.topology;
        m_host.message(QString("Fitted %1 particles: %2 components, %3 boundary loops, genus %4")
                           .arg(result.stats.particles).arg(t.components).arg(t.boundaryLoops).arg(t.genus),
                       6000);
    } else if (error == "cancelled") {
        m_host.message("Fit cancelled", 4000);
    } else {
        m_host.error(error);
    }
    emit fitFinished(error);
}

void Jobs::importSolid() {
    const QString path =
        QFileDialog::getOpenFileName(m_host.window, "Import solid", {}, "Closed meshes (*.obj *.ply *.stl *.off *.glb *.gltf)");
    if (path.isEmpty()) return;
    try {
        const Mesh m = io::importSolid(path);
        Vec3 centre = Vec3::Zero();
        for (const Vec3& v : m.vertices) centre += v / double(m.vertices.size());
        std::vector<Vec3> local;
        for (const Vec3& v : m.vertices) local.push_back(v - centre);   // the solid's frame at its centroid
        std::vector<Eigen::Vector3i> tris;
        for (const Face& f : m.faces) tris.emplace_back(f[0], f[1], f[2]);
        Solid so;
        so.shape = SolidShape::Mesh;
        so.mesh = std::make_shared<TriangleMesh>(std::move(local), std::move(tris));
        so.position = centre;
        so.size = Vec3::Ones();
        so.name = QFileInfo(path).completeBaseName().toStdString();
        m_host.document()->commit("Import solid", [so](World& w) { w.addSolid(so); });
        m_host.message(QString("Imported %1 (%2 triangles) as a shaper").arg(path).arg(m.faces.size()), 4000);
    } catch (const io::MeshError& e) {
        m_host.error(QString::fromStdString(e.what()));
    } catch (const std::invalid_argument& e) {
        m_host.error(path + ": " + e.what());
    }
}

}  // namespace surfel::app
