// SPDX-License-Identifier: GPL-3.0-or-later
#include "particle_view.h"

#include "software_view.h"

#include <QElapsedTimer>
#include <QOpenGLContext>

namespace surfel::views {

namespace {

void* qtGetProcAddress(const char* name, void* context) {
    return reinterpret_cast<void*>(static_cast<QOpenGLContext*>(context)->getProcAddress(name));
}

}  // namespace

QSurfaceFormat viewFormat() {
    QSurfaceFormat f;
    f.setVersion(3, 3);
    f.setProfile(QSurfaceFormat::CoreProfile);
    f.setDepthBufferSize(24);
    return f;
}

bool openGlAvailable(QString* why) {
    QOpenGLContext probe;
    probe.setFormat(viewFormat());
    if (!probe.create()) {
        if (why) *why = "this platform gives no OpenGL context";
        return false;
    }
    if (probe.format().version() < qMakePair(3, 3)) {
        if (why) *why = QString("OpenGL %1.%2 is older than the 3.3 the view needs")
                            .arg(probe.format().majorVersion()).arg(probe.format().minorVersion());
        return false;
    }
    return true;
}

ParticleView::ParticleView(QWidget* parent) : QOpenGLWidget(parent) {
    setFormat(viewFormat());
    setFocusPolicy(Qt::StrongFocus);
    // poll for a newer snapshot at display rate; repaint only when there is one
    connect(&m_timer, &QTimer::timeout, this, &ParticleView::poll);
    m_timer.start(16);
}

ParticleView::~ParticleView() { releaseGl(); }

void ParticleView::setSource(SnapshotSource source) {
    m_state.setSource(std::move(source));
    m_meshes.reset();   // a new document's revisions start again from 1
    poll();
    update();
}

void ParticleView::setMode(render::RenderMode mode) {
    m_state.mode = mode;
    if (m_state.snapshot && render::needsMesh(mode)) m_meshes.submit(m_state.snapshot);
    update();
}

void ParticleView::setSelection(const std::set<model::ParticleId>& ids) {
    m_state.selectedIds = ids;
    m_state.updateSelectionMask();
    update();
}

void ParticleView::frameAll() {
    m_state.frameAll();
    update();
}

void ParticleView::poll() {
    if (!m_state.poll()) return;
    if (render::needsMesh(m_state.mode)) m_meshes.submit(m_state.snapshot);
    update();
}

void ParticleView::initializeGL() {
    QOpenGLContext* ctx = context();
    if (!ctx || !ctx->isValid()) {
        m_glStatus = "no OpenGL context on this platform";
        return;
    }
    connect(ctx, &QOpenGLContext::aboutToBeDestroyed, this, &ParticleView::releaseGl, Qt::DirectConnection);
    std::string error;
    if (!m_renderer.initialize(&qtGetProcAddress, ctx, &error)) {
        m_glStatus = QString::fromStdString(error);
        return;
    }
    m_glStatus.clear();
}

void ParticleView::releaseGl() {
    if (!m_renderer.initialized()) return;
    makeCurrent();
    m_renderer.release();
    doneCurrent();
}

void ParticleView::resizeGL(int w, int h) {
    m_state.camera.width = int(w * devicePixelRatioF());
    m_state.camera.height = int(h * devicePixelRatioF());
}

void ParticleView::paintGL() {
    if (!m_renderer.initialized() || !m_state.snapshot) return;
    QElapsedTimer clock;
    clock.start();
    const std::shared_ptr<const SurfaceMesh> mesh = m_meshes.latest();
    const render::RenderScene scene = m_state.scene(mesh ? &mesh->mesh : nullptr);
    // a mesh of an older revision may have other vertex counts: draw it only
    // when it matches, else fall back to discs until the worker catches up
    render::RenderMode mode = m_state.mode;
    if (render::needsMesh(mode) && (!mesh || mesh->mesh.vertices.size() != m_state.snapshot->p.size()))
        mode = render::RenderMode::Discs;
    m_renderer.draw(scene, m_state.camera, mode);
    m_drawnRevision = m_state.snapshot->revision;
    ++m_framesDrawn;
    m_frameMs = clock.nsecsElapsed() * 1e-6;   // CPU side; the GPU finishes asynchronously
}

SceneView* createSceneView(QWidget* parent) {
    if (openGlAvailable()) return new ParticleView(parent);
    return new SoftwareView(parent);
}

}  // namespace surfel::views
