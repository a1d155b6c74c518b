#include "ruler_panel.h"

#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>

namespace voxplore::widgets {

RulerPanel::RulerPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  hint_ =
      new QLabel(tr("Tools > Measure (M), then click two points in the 3D view or a slice."), this);
  hint_->setWordWrap(true);
  list_ = new QListWidget(this);
  list_->setObjectName("rulerList");
  list_->setMinimumHeight(60);
  list_->installEventFilter(this);
  delete_ = new QPushButton(tr("Delete"), this);
  delete_->setObjectName("deleteRuler");
  delete_->setToolTip(tr("Delete the selected ruler (Delete in the list)"));
  deleteAll_ = new QPushButton(tr("Delete All"), this);
  deleteAll_->setObjectName("deleteAllRulers");
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(delete_);
  buttons->addWidget(deleteAll_);
  buttons->addStretch(1);
  layout->addWidget(hint_);
  layout->addWidget(list_, 1);
  layout->addLayout(buttons);
  connect(delete_, &QPushButton::clicked, this, &RulerPanel::deleteSelected);
  connect(deleteAll_, &QPushButton::clicked, this, &RulerPanel::deleteAllRequested);
  connect(list_, &QListWidget::currentRowChanged, this, &RulerPanel::updateButtons);
  updateButtons();
}

void RulerPanel::setRulers(const QStringList& entries) {
  const int row = list_->currentRow();
  list_->clear();
  list_->addItems(entries);
  if (!entries.isEmpty() && row >= 0) list_->setCurrentRow(std::min(row, int(entries.size()) - 1));
  updateButtons();
}

QStringList RulerPanel::entries() const {
  QStringList out;
  for (int i = 0; i < list_->count(); ++i) out << list_->item(i)->text();
  return out;
}

void RulerPanel::deleteSelected() {
  const int row = list_->currentRow();
  if (row >= 0 && row < list_->count()) emit deleteRequested(row);
}

void RulerPanel::updateButtons() {
  delete_->setEnabled(list_->currentRow() >= 0 && list_->count() > 0);
  deleteAll_->setEnabled(list_->count() > 0);
}

bool RulerPanel::eventFilter(QObject* watched, QEvent* event) {
  if (watched == list_ && event->type() == QEvent::KeyPress) {
    const int key = static_cast<QKeyEvent*>(event)->key();
    if (key == Qt::Key_Delete || key == Qt::Key_Backspace) {
      deleteSelected();
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace voxplore::widgets
