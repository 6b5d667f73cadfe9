// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A ToolContext without widgets: a real perspective camera (views::Camera,
// the editor's own projection and picking) and a real Document, so a tool's
// edits run on a running solver thread and its strokes are real undo steps.
// The context can record what each edit did to the particles: a copy of
// them just before and just after the edit, taken on the solver thread
// around the edit itself, so no solver step falls between the two.
#include "app/document.h"
#include "model/io/scene_file.h"
#include "tools/tool.h"
#include "views/camera.h"
#include "views/picking.h"

#include <QThread>
#include <QtTest>
#include <mutex>

namespace surfel::test {

enum class ViewKind { Top, Front, Orbit };

inline const char* viewName(ViewKind v) { return v == ViewKind::Top ? "top" : v == ViewKind::Front ? "front" : "orbit"; }

/// The editor's view presets (MainWindow: Top is yaw -90, pitch 1.55; Front
/// yaw -90, pitch 0) and an orbited view (the camera's default, 29 degrees
/// of yaw and 26 of pitch), framing the box lo..hi in a 600 x 450 view.
inline views::Camera cameraFor(ViewKind v, const model::Vec3& lo, const model::Vec3& hi) {
    views::Camera c;
    c.width = 600;
    c.height = 450;
    if (v == ViewKind::Top) c.yaw = -M_PI / 2, c.pitch = 1.55;
    else if (v == ViewKind::Front) c.yaw = -M_PI / 2, c.pitch = 0;
    else c.yaw = 0.5, c.pitch = 0.45;
    c.frame(lo, hi);
    return c;
}

/// One edit's effect on the particles.
struct EditRecord {
    model::ParticleSet before, after;
};

/// The world as a file, less its step counter (undo restores what a stroke
/// changed; the count of steps goes on).
inline QByteArray worldBytes(app::Document& doc) {
    model::World w = doc.worldNow();
    w.setStepCount(0);
    return model::io::serializeScene(w);
}

class FakeContext final : public tools::ToolContext {
public:
    FakeContext(app::Document& doc, views::Camera camera) : m_doc(doc), m_camera(camera) {}
    const views::Camera& camera() const { return m_camera; }

    int pickParticle(const model::Snapshot& s, double x, double y) const override {
        return views::pickParticle(s, m_camera, x, y);
    }
    std::vector<int> particlesInRect(const model::Snapshot& s, double x0, double y0, double x1, double y1) const override {
        return views::particlesInRect(s, m_camera, x0, y0, x1, y1);
    }
    model::Vec3 surfacePoint(const model::Snapshot* s, double x, double y) const override {
        return views::pointAtDepth(m_camera, x, y, s ? views::inferDepth(*s, m_camera, x, y) : m_camera.distance);
    }
    std::optional<model::Vec3> surfaceUnder(const model::Snapshot& s, double x, double y) const override {
        return views::surfaceUnder(s, m_camera, x, y);
    }
    double depthOf(const model::Vec3& p) const override { return m_camera.project(p).z(); }
    model::Vec3 pointAtDepth(double x, double y, double depth) const override {
        return views::pointAtDepth(m_camera, x, y, depth);
    }
    model::Vec3 viewDirection() const override { return m_camera.forward(); }
    Ray ray(double x, double y) const override {
        Ray r;
        m_camera.ray(x, y, r.origin, r.direction);
        r.nearT = m_camera.nearPlane();
        r.farT = m_camera.farPlane();
        return r;
    }
    model::SnapshotPtr snapshot() const override { return m_read = m_doc.host().snapshot(); }
    /// The snapshot the tool last read during the latest press (what it
    /// picked in and took depths from).
    const model::SnapshotPtr& pressSnapshot() const { return m_pressRead; }
    /// The snapshot the tool read last (at a release, what it selected in).
    const model::SnapshotPtr& lastSnapshot() const { return m_read; }
    std::set<model::ParticleId>& selection() override { return m_doc.selection(); }
    void selectionChanged() override {}

    /// The first stroke also keeps the world as it was at its start: the
    /// solver is paused for the moment it takes to copy it and open the
    /// stroke, so the copy is the state the stroke's undo step holds.
    void beginStroke(const QString& name) override {
        ++m_strokes;
        if (!m_start.isEmpty()) {
            m_doc.beginStroke(name);
            return;
        }
        const bool wasRunning = m_doc.host().running();
        m_doc.host().setRunning(false);
        m_doc.sync();
        m_start = worldBytes(m_doc);
        m_doc.beginStroke(name);
        m_doc.sync();
        m_doc.host().setRunning(wasRunning);
    }
    void edit(model::Edit e) override {
        if (!m_recording) {
            m_doc.edit(std::move(e));
            return;
        }
        m_doc.edit([e = std::move(e), log = m_log](model::World& w) {
            EditRecord r;
            r.before = w.particles();
            e(w);
            r.after = w.particles();
            std::lock_guard lock(log->mutex);
            log->records.push_back(std::move(r));
        });
    }
    void endStroke() override { m_doc.endStroke(); }
    void cancelStroke() override { m_doc.cancelStroke(); }

    /// Records every edit from now on (read the records after a sync).
    void record(bool on) { m_recording = on; }
    std::vector<EditRecord> records() const {
        std::lock_guard lock(m_log->mutex);
        return m_log->records;
    }
    void clearRecords() {
        std::lock_guard lock(m_log->mutex);
        m_log->records.clear();
    }
    int strokes() const { return m_strokes; }
    /// The world at the start of the first stroke (empty before one).
    const QByteArray& startBytes() const { return m_start; }

    /// The pixel a world point is drawn at.
    tools::Pointer at(const model::Vec3& p, bool shift = false, bool ctrl = false) const {
        const model::Vec3 q = m_camera.project(p);
        return {q.x(), q.y(), shift, ctrl};
    }
    /// Press, `moves` evenly spaced moves and release, as a person drags; the
    /// view takes the newest snapshot after each event (the solver steps
    /// meanwhile). `beforeRelease` runs after the last move.
    template <class F>
    void drag(tools::Tool& t, tools::Pointer from, tools::Pointer to, int moves, F&& beforeRelease) {
        m_read.reset();
        t.press(*this, from);
        m_pressRead = m_read;
        between();
        for (int k = 1; k <= moves; ++k) {
            tools::Pointer p = from;
            p.x += (to.x - from.x) * k / moves;
            p.y += (to.y - from.y) * k / moves;
            t.move(*this, p);
            between();
        }
        beforeRelease();
        t.release(*this, to);
        between();
    }
    /// In lockstep the solver is paused and takes exactly `steps` steps
    /// after each pointer event (on its own thread, as when running), so a
    /// stroke's interleaving with the simulation does not depend on how fast
    /// the machine is; 0 (the default): the solver runs freely.
    void setLockstep(int steps) { m_lockstep = steps; }
    void drag(tools::Tool& t, tools::Pointer from, tools::Pointer to, int moves = 12) {
        drag(t, from, to, moves, [] {});
    }
    /// A drag whose edits are recorded: what each edit did, press to release.
    std::vector<EditRecord> recordedDrag(tools::Tool& t, tools::Pointer from, tools::Pointer to, int moves) {
        clearRecords();
        record(true);
        drag(t, from, to, moves);
        record(false);
        return records();
    }
    void click(tools::Tool& t, tools::Pointer p) {
        m_read.reset();
        t.press(*this, p);
        m_pressRead = m_read;
        t.release(*this, p);
        between();
    }

private:
    /// The view takes the newest snapshot after each event.
    void between() {
        m_doc.sync();
        if (m_lockstep <= 0) return;
        m_doc.host().runSteps(m_lockstep);
        m_doc.sync();
    }
    struct Log {
        std::mutex mutex;
        std::vector<EditRecord> records;
    };
    app::Document& m_doc;
    views::Camera m_camera;
    std::shared_ptr<Log> m_log = std::make_shared<Log>();
    bool m_recording = false;
    int m_strokes = 0, m_lockstep = 0;
    QByteArray m_start;
    mutable model::SnapshotPtr m_read;
    model::SnapshotPtr m_pressRead;
};

}  // namespace surfel::test
