// The Rulers panel: one line per ruler with its length, Delete for the selected one (or the
// Delete key in the list) and Delete All. The window owns the rulers; the panel shows them and
// asks for deletions.
#pragma once

#include <QStringList>
#include <QWidget>

class QLabel;
class QListWidget;
class QPushButton;

namespace voxplore::widgets {

class RulerPanel : public QWidget {
  Q_OBJECT

 public:
  explicit RulerPanel(QWidget* parent = nullptr);

  /// One entry per ruler ("Ruler 1: 12.35 mm"); the selection stays on its row when it can.
  void setRulers(const QStringList& entries);
  QStringList entries() const;
  QListWidget* list() const { return list_; }

 signals:
  void deleteRequested(int index);
  void deleteAllRequested();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void deleteSelected();
  void updateButtons();

  QLabel* hint_ = nullptr;
  QListWidget* list_ = nullptr;
  QPushButton* delete_ = nullptr;
  QPushButton* deleteAll_ = nullptr;
};

}  // namespace voxplore::widgets
