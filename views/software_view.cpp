// SPDX-License-Identifier: GPL-3.0-or-later
#include "software_view.h"

#include "views/mesh_worker.h"
#include "views/render/osmesa_context.h"

#include <QElapsedTimer>
#include <QPainter>

namespace surfel::views {

SoftwareView::SoftwareView(QWidget* parent) : QWidget(parent) {
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(160, 120);
    connect(&m_timer, &QTimer::timeout, this, &SoftwareView::poll);
    m_timer.start(33);   // software rendering: 30 Hz is plenty
}

void SoftwareView::setSource(SnapshotSource source) {
    m_state.setSource(std::move(source));
    m_meshRevision = 0;   // the mesh is the old source's (revisions count from 1)
    poll();
    refresh();
}

void SoftwareView::setMode(render::RenderMode mode) {
    m_state.mode = mode;
    refresh();
}

void SoftwareView::setSelection(const std::set<model::ParticleId>& ids) {
    m_state.selectedIds = ids;
    m_state.updateSelectionMask();
    refresh();
}

void SoftwareView::frameAll() {
    m_state.frameAll();
    refresh();
}

void SoftwareView::refresh() {
    m_dirty = true;
    update();
}

void SoftwareView::poll() {
    if (m_state.poll()) refresh();
}

void SoftwareView::resizeEvent(QResizeEvent*) {
    m_state.camera.width = std::max(1, width());
    m_state.camera.height = std::max(1, height());
    m_dirty = true;
}

void SoftwareView::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    if (m_dirty && m_state.snapshot) {
        QElapsedTimer clock;
        clock.start();
        m_state.camera.width = std::max(1, width());
        m_state.camera.height = std::max(1, height());
        if (render::needsMesh(m_state.mode) && m_meshRevision != m_state.snapshot->revision) {
            m_mesh = triangulateSnapshot(*m_state.snapshot);
            m_meshRevision = m_state.snapshot->revision;
        }
        std::vector<std::uint8_t> rgba;
        std::string error;
        const render::RenderScene scene = m_state.scene(&m_mesh);
        if (render::renderOffscreen(scene, m_state.camera, m_state.mode, rgba, &error)) {
            m_image = QImage(rgba.data(), m_state.camera.width, m_state.camera.height, 4 * m_state.camera.width,
                             QImage::Format_RGBA8888).copy();
            m_status.clear();
        } else {
            m_status = QString::fromStdString(error);
        }
        m_dirty = false;
        m_frameMs = clock.nsecsElapsed() * 1e-6;
    }
    if (!m_image.isNull()) painter.drawImage(0, 0, m_image);
    else painter.fillRect(rect(), QColor(33, 36, 41));
    if (!m_status.isEmpty()) painter.drawText(rect(), Qt::AlignCenter, m_status);
}

}  // namespace surfel::views
