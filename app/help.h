// The Help menu's pages: the keyboard shortcuts (made from the window's actions and the
// widgets' own key tables, so the page lists what the window really answers) and a short user
// guide.
#pragma once

#include <QList>
#include <QString>

class QMenuBar;
class QWidget;

namespace voxplore::app {

/// One row of the shortcuts page.
struct ShortcutRow {
  QString area;  ///< "File", "View", "Render view", "Transfer function"
  QString input;
  QString action;
};

/// Every shortcut of the menus' actions (with their menu), then the render view's and the
/// transfer-function editor's keys and mouse gestures.
QList<ShortcutRow> shortcutRows(const QMenuBar* menus);

/// Opens the shortcuts page (object name "shortcutsDialog") over `parent`; returns at once.
void showShortcuts(QWidget* parent, const QMenuBar* menus);
/// Opens the user guide (object name "userGuide") over `parent`; returns at once.
void showUserGuide(QWidget* parent);

}  // namespace voxplore::app
