// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The live 3-D view: a QOpenGLWidget host for the shared renderer. It draws
/// the newest snapshot of a SolverHost at display rate and never waits for
/// the solver; shaded and wireframe modes use meshes triangulated on a
/// worker thread. Without OpenGL (e.g. the offscreen platform) it stays
/// blank and says why in glStatus().

#include "views/camera.h"
#include "views/mesh_worker.h"
#include "views/render/renderer.h"
#include "views/scene_view.h"
#include "views/view_state.h"

#include <QOpenGLWidget>
#include <QSurfaceFormat>
#include <QTimer>

namespace surfel::views {

/// Whether this platform can give the view an OpenGL 3.3 core context. Ask
/// before showing a ParticleView: Qt 6.4 crashes flushing a QOpenGLWidget on
/// platforms without GL (offscreen), so callers show a fallback instead.
bool openGlAvailable(QString* why = nullptr);
/// The surface format the view asks for (OpenGL 3.3 core, depth buffer).
QSurfaceFormat viewFormat();

class ParticleView : public QOpenGLWidget, public SceneView {
    Q_OBJECT
public:
    explicit ParticleView(QWidget* parent = nullptr);
    ~ParticleView() override;

    QWidget* widget() override { return this; }
    void setSource(SnapshotSource source) override;
    model::SnapshotPtr currentSnapshot() const override { return m_state.snapshot; }
    Camera& camera() override { return m_state.camera; }
    void setMode(render::RenderMode mode) override;
    render::RenderMode mode() const override { return m_state.mode; }
    void setSelection(const std::set<model::ParticleId>& ids) override;
    void frameAll() override;
    double frameMs() const override { return m_frameMs; }
    void refresh() override { update(); }

    /// Empty while OpenGL works, else the reason it does not.
    QString glStatus() const { return m_glStatus; }
    /// The newest mesh of the current source (null before the first).
    std::shared_ptr<const SurfaceMesh> mesh() const { return m_meshes.latest(); }
    /// Revision of the snapshot drawn last (0: none yet).
    std::uint64_t drawnRevision() const { return m_drawnRevision; }
    /// Frames drawn since the view was made (for the editor benchmark).
    std::uint64_t framesDrawn() const { return m_framesDrawn; }

protected:
    void initializeGL() override;
    void paintGL() override;
    void resizeGL(int w, int h) override;

private:
    void poll();
    void releaseGl();

    ViewState m_state;
    MeshWorker m_meshes;
    render::Renderer m_renderer;
    QTimer m_timer;
    QString m_glStatus = "OpenGL not initialised yet";
    std::uint64_t m_drawnRevision = 0, m_framesDrawn = 0;
    double m_frameMs = 0;
};

}  // namespace surfel::views
