// SPDX-License-Identifier: GPL-3.0-or-later
#include "solver_panel.h"

#include <QChart>
#include <QChartView>
#include <QDateTime>
#include <QFormLayout>
#include <QLabel>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QValueAxis>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace surfel::app {

namespace {
constexpr std::size_t kHistory = 600;   // samples kept (a minute at the window's 10 Hz)
constexpr double kFloor = 1e-12;        // log axes need positive values
}  // namespace

SolverPanel::SolverPanel(Source source, QWidget* parent) : QWidget(parent), m_source(std::move(source)) {
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    m_rate = new QLabel("-", this);
    m_step = new QLabel("-", this);
    m_margin = new QLabel("-", this);
    m_awake = new QLabel("-", this);
    m_margin->setObjectName("solver.margin");
    m_rate->setObjectName("solver.rate");
    m_margin->setToolTip("estimated largest stable step / step in use; below 1 the run is past the limit");
    form->addRow("steps / s", m_rate);
    form->addRow("step", m_step);
    form->addRow("stability margin", m_margin);
    form->addRow("awake", m_awake);
    layout->addLayout(form);

    auto* chart = new QChart;
    chart->legend()->setAlignment(Qt::AlignBottom);
    chart->setMargins(QMargins(2, 2, 2, 2));
    m_residual = new QLineSeries;
    m_residual->setName("max force");
    m_kinetic = new QLineSeries;
    m_kinetic->setName("kinetic energy");
    chart->addSeries(m_residual);
    chart->addSeries(m_kinetic);
    m_x = new QValueAxis;
    m_x->setTitleText("step");
    m_x->setLabelFormat("%.0f");
    m_y = new QLogValueAxis;
    m_y->setLabelFormat("%.0e");
    m_y->setRange(1e-8, 1e2);
    chart->addAxis(m_x, Qt::AlignBottom);
    chart->addAxis(m_y, Qt::AlignLeft);
    for (QLineSeries* s : {m_residual, m_kinetic}) {
        s->attachAxis(m_x);
        s->attachAxis(m_y);
    }
    auto* view = new QChartView(chart, this);
    view->setObjectName("solver.chart");
    view->setRenderHint(QPainter::Antialiasing);
    view->setMinimumHeight(180);
    layout->addWidget(view, 1);
}

void SolverPanel::clear() {
    m_history.clear();
    m_lastRevision = 0;
    m_lastMs = 0;
    redraw();
}

QString SolverPanel::marginText() const { return m_margin->text(); }
QString SolverPanel::rateText() const { return m_rate->text(); }

void SolverPanel::sample() {
    const model::SnapshotPtr s = m_source ? m_source() : nullptr;
    if (!s || s->revision == m_lastRevision) return;
    m_lastRevision = s->revision;
    const qint64 now = QDateTime::currentMSecsSinceEpoch();
    if (m_lastMs > 0 && now > m_lastMs && s->step >= m_lastStep)
        m_rate->setText(QString::number(1000.0 * double(s->step - m_lastStep) / double(now - m_lastMs), 'f', 0));
    m_lastMs = now;
    m_lastStep = s->step;
    m_step->setText(QString("%1").arg(s->dt, 0, 'g', 4));
    if (!s->solver.limitKnown) m_margin->setText("not estimated yet");
    else if (std::isinf(s->solver.stepLimit))
        m_margin->setText(s->solver.implicit ? "no linear limit (implicit)" : "nothing free to limit it");
    else
        m_margin->setText(QString("%1x (limit %2)").arg(s->solver.stepLimit / s->dt, 0, 'f', 2).arg(s->solver.stepLimit, 0, 'g', 3));
    m_awake->setText(QString("%1 of %2").arg(s->size() - s->asleep).arg(s->size()));
    if (!m_history.empty() && s->step < m_history.back().step) m_history.clear();   // another world
    if (m_history.empty() || s->step > m_history.back().step) {
        m_history.push_back({s->step, std::max(s->maxForce, kFloor), std::max(s->kinetic, kFloor)});
        if (m_history.size() > kHistory) m_history.pop_front();
    }
    redraw();
}

void SolverPanel::redraw() {
    QList<QPointF> residual, kinetic;
    double lo = 1e300, hi = 0;
    for (const Sample& h : m_history) {
        residual.append(QPointF(double(h.step), h.residual));
        kinetic.append(QPointF(double(h.step), h.kinetic));
        lo = std::min({lo, h.residual, h.kinetic});
        hi = std::max({hi, h.residual, h.kinetic});
    }
    m_residual->replace(residual);
    m_kinetic->replace(kinetic);
    if (m_history.empty()) return;
    m_x->setRange(double(m_history.front().step), double(std::max(m_history.back().step, m_history.front().step + 1)));
    m_y->setRange(std::pow(10, std::floor(std::log10(lo))), std::pow(10, std::ceil(std::log10(hi * 1.01))));
}

}  // namespace surfel::app
