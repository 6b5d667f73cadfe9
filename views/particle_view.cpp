// SPDX-License-Identifier: GPL-3.0-or-later
#include "particle_view.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QWheelEvent>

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
    // poll for a newer snapshot at display rate; repaint only when there is one
    connect(&m_timer, &QTimer::timeout, this, &ParticleView::poll);
    m_timer.start(16);
}

ParticleView::~ParticleView() { releaseGl(); }

void ParticleView::setSource(SnapshotSource source) {
    m_source = std::move(source);
    poll();
}

void ParticleView::setMode(render::RenderMode mode) {
    m_mode = mode;
    if (m_snapshot && render::needsMesh(mode)) m_meshes.submit(m_snapshot);
    update();
}

void ParticleView::frameAll() {
    if (!m_snapshot || m_snapshot->p.empty()) return;
    Vec3 lo = m_snapshot->p[0], hi = lo;
    for (const Vec3& p : m_snapshot->p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    m_camera.frame(lo, hi);
    update();
}

void ParticleView::poll() {
    if (!m_source) return;
    model::SnapshotPtr s = m_source();
    const bool newer = s && (!m_snapshot || s->revision != m_snapshot->revision);
    if (!newer) return;
    const bool first = !m_snapshot;
    m_snapshot = std::move(s);
    if (render::needsMesh(m_mode)) m_meshes.submit(m_snapshot);
    if (first) frameAll();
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
    m_camera.width = int(w * devicePixelRatioF());
    m_camera.height = int(h * devicePixelRatioF());
}

void ParticleView::paintGL() {
    if (!m_renderer.initialized() || !m_snapshot) return;
    render::RenderScene scene;
    scene.positions = &m_snapshot->p;
    scene.frames = &m_snapshot->q;
    scene.flags = &m_snapshot->flags;
    scene.heat = &m_snapshot->heat;
    scene.r0 = m_snapshot->r0;
    const std::shared_ptr<const SurfaceMesh> mesh = m_meshes.latest();
    if (mesh) scene.mesh = &mesh->mesh;
    // a mesh of an older revision has other vertex counts: draw it only when
    // it matches, else fall back to discs until the worker catches up
    render::RenderMode mode = m_mode;
    if (render::needsMesh(mode) && (!mesh || mesh->mesh.vertices.size() != m_snapshot->p.size()))
        mode = render::RenderMode::Discs;
    m_renderer.draw(scene, m_camera, mode);
    m_drawnRevision = m_snapshot->revision;
}

void ParticleView::wheelEvent(QWheelEvent* e) {
    m_camera.zoom(std::pow(0.999, e->angleDelta().y()));
    update();
}

void ParticleView::mousePressEvent(QMouseEvent* e) { m_lastMouse = e->position().toPoint(); }

void ParticleView::mouseMoveEvent(QMouseEvent* e) {
    const QPoint d = e->position().toPoint() - m_lastMouse;
    m_lastMouse = e->position().toPoint();
    if (e->buttons() & (Qt::MiddleButton | Qt::LeftButton)) {
        m_camera.orbit(-0.01 * d.x(), 0.01 * d.y());
        update();
    }
}

}  // namespace surfel::views
