// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Driving the offscreen editor as a person does: mouse events with explicit
// buttons (QTest::mouseMove does not drag) and waiting for the view to show
// the world as it is.
#include "app/main_window.h"

#include <QApplication>
#include <QMouseEvent>
#include <QtTest>

namespace surfel::test {

inline void mouse(QWidget* w, QEvent::Type type, QPointF at, Qt::MouseButton button, Qt::MouseButtons held,
                  Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, at, w->mapToGlobal(at), button, held, mods);
    QApplication::sendEvent(w, &e);
}

inline void click(QWidget* w, QPointF at, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    mouse(w, QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton, mods);
    mouse(w, QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton, mods);
}

/// Press, `moves` evenly spaced moves, release.
inline void drag(QWidget* w, QPointF from, QPointF to, int moves = 4, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    mouse(w, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton, mods);
    for (int k = 1; k <= moves; ++k)
        mouse(w, QEvent::MouseMove, from + (to - from) * (double(k) / moves), Qt::NoButton, Qt::LeftButton, mods);
    mouse(w, QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton, mods);
}

/// Applies pending edits and waits until the view has taken the newest snapshot.
inline model::SnapshotPtr settle(app::MainWindow& window) {
    window.document().sync();
    const std::uint64_t want = window.document().host().snapshot()->revision;
    auto current = [&] { return window.view().currentSnapshot(); };
    // a timeout fails the test: what follows would check a stale snapshot
    // (20 s: beside a busy process the view's timer and the solver share a core)
    if (!QTest::qWaitFor([&] { return current() && current()->revision >= want; }, 20000))
        QTest::qFail("the view did not take the newest snapshot within 20 s", __FILE__, __LINE__);
    return current();
}

}  // namespace surfel::test
