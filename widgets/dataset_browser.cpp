#include "dataset_browser.h"

#include <QFileInfo>
#include <QFileSystemModel>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QLocale>
#include <QTreeView>
#include <QVBoxLayout>

#include "io/volume_io.h"

namespace voxplore::widgets {

QStringList DatasetBrowser::nameFilters() {
  QStringList f;
  for (const std::string& ext : supportedVolumeExtensions()) f << "*" + QString::fromStdString(ext);
  f << "*.voxplore";
  return f;
}

DatasetBrowser::DatasetBrowser(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  model_ = new QFileSystemModel(this);
  model_->setNameFilters(nameFilters());
  model_->setNameFilterDisables(false);
  model_->setFilter(QDir::AllDirs | QDir::Files | QDir::NoDotAndDotDot);
  tree_ = new QTreeView(this);
  tree_->setObjectName("tree");
  tree_->setModel(model_);
  tree_->setColumnHidden(2, true);
  tree_->setColumnHidden(3, true);
  tree_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  info_ = new QLabel(this);
  info_->setWordWrap(true);
  info_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  recent_ = new QListWidget(this);
  recent_->setObjectName("recent");
  recent_->setMaximumHeight(110);
  layout->addWidget(tree_, 1);
  layout->addWidget(info_);
  layout->addWidget(new QLabel(tr("Recent files"), this));
  layout->addWidget(recent_);
  connect(tree_, &QTreeView::activated, this, [this](const QModelIndex& i) {
    if (!model_->isDir(i)) emit openRequested(model_->filePath(i));
  });
  connect(tree_->selectionModel(), &QItemSelectionModel::currentChanged, this,
          [this](const QModelIndex& i) { showInfo(model_->filePath(i)); });
  connect(recent_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
    emit openRequested(item->data(Qt::UserRole).toString());
  });
}

void DatasetBrowser::setRoot(const QString& folder) {
  tree_->setRootIndex(model_->setRootPath(folder));
}

QString DatasetBrowser::root() const {
  return model_->rootPath();
}

void DatasetBrowser::setRecentFiles(const QStringList& files) {
  recent_->clear();
  for (const QString& f : files) {
    auto* item = new QListWidgetItem(QFileInfo(f).fileName(), recent_);
    item->setToolTip(f);
    item->setData(Qt::UserRole, f);
  }
}

void DatasetBrowser::showInfo(const QString& path) {
  const QFileInfo fi(path);
  if (!fi.isFile()) {
    info_->clear();
    return;
  }
  QString format;
  try {
    format = QString::fromUtf8(volumeFormatName(detectVolumeFormat(path.toStdString(), false)));
  } catch (const std::exception&) {
    format = fi.suffix() == "voxplore" ? tr("session") : tr("unknown format");
  }
  info_->setText(
      tr("%1\n%2, %3 on disk").arg(fi.fileName(), format, QLocale().formattedDataSize(fi.size())));
}

}  // namespace voxplore::widgets
