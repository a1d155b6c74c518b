#include "dataset_browser.h"

#include <QFileInfo>
#include <QFileSystemModel>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QLocale>
#include <QTreeView>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>

#include "core/error.h"
#include "io/dicom.h"
#include "io/hdf5_reader.h"
#include "io/netcdf.h"
#include "io/raw_import.h"
#include "io/volume_io.h"

namespace voxplore::widgets {

QStringList DatasetBrowser::nameFilters() {
  QStringList f;
  for (const std::string& ext : supportedVolumeExtensions()) f << "*" + QString::fromStdString(ext);
  f << "*.voxplore";
  return f;
}

DatasetBrowser::DatasetBrowser(QWidget* parent) : QWidget(parent) {
  pool_.setMaxThreadCount(1);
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
  info_->setObjectName("info");
  info_->setWordWrap(true);
  info_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  datasets_ = new QListWidget(this);
  datasets_->setObjectName("datasets");
  datasets_->setMaximumHeight(110);
  datasets_->setVisible(false);
  recent_ = new QListWidget(this);
  recent_->setObjectName("recent");
  recent_->setMaximumHeight(110);
  layout->addWidget(tree_, 1);
  layout->addWidget(info_);
  layout->addWidget(datasets_);
  layout->addWidget(new QLabel(tr("Recent files"), this));
  layout->addWidget(recent_);
  connect(tree_, &QTreeView::activated, this, [this](const QModelIndex& i) {
    if (!model_->isDir(i)) emit openRequested(model_->filePath(i), {});
  });
  connect(tree_->selectionModel(), &QItemSelectionModel::currentChanged, this,
          [this](const QModelIndex& i) {
            // A folder is described when it holds a DICOM series.
            if (!model_->isDir(i) || isDicomFolder(model_->filePath(i).toStdString()))
              select(model_->filePath(i));
          });
  connect(datasets_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
    emit openRequested(item->data(Qt::UserRole + 1).toString(),
                       item->data(Qt::UserRole).toString());
  });
  connect(recent_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
    emit openRequested(item->data(Qt::UserRole).toString(), {});
  });
  connect(&watcher_, &QFutureWatcher<FileInfo>::finished, this, [this] {
    const FileInfo fi = watcher_.result();
    if (fi.path == pending_)
      showInfo(fi);
    else if (!pending_.isEmpty())
      select(pending_);  // the selection moved on meanwhile
  });
}

DatasetBrowser::~DatasetBrowser() {
  watcher_.waitForFinished();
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

QString DatasetBrowser::infoText() const {
  return info_->text();
}
int DatasetBrowser::datasetCount() const {
  return datasets_->count();
}

void DatasetBrowser::select(const QString& path) {
  pending_ = path;
  info_->setText(tr("Reading %1...").arg(QFileInfo(path).fileName()));
  if (watcher_.isRunning()) return;  // picked up when the current one finishes
  watcher_.setFuture(QtConcurrent::run(&pool_, [path] { return describe(path); }));
}

FileInfo DatasetBrowser::describe(const QString& path) {
  FileInfo out;
  out.path = path;
  const QFileInfo fi(path);
  const QLocale locale;
  const std::string p = path.toStdString();
  try {
    if (fi.suffix().compare("voxplore", Qt::CaseInsensitive) == 0) {
      out.text = QObject::tr("%1\nVoxplore session, %2")
                     .arg(fi.fileName(), locale.formattedDataSize(fi.size()));
      return out;
    }
    const QString suffix = fi.suffix().toLower();
    if (!fi.isDir() &&
        (suffix == "nc" || suffix == "nc4" || suffix == "cdf" || isClassicNetcdfFile(p))) {
      // (Before HDF5: a NetCDF-4 file is an HDF5 file too.)
      for (const NetcdfVariableInfo& v : listNetcdfVariables(p)) {
        out.datasets << QString::fromStdString(v.name);
        out.datasetLabels << QObject::tr("%1   %2 x %3 x %4  %5%6%7")
                                 .arg(QString::fromStdString(v.name))
                                 .arg(v.dims[0])
                                 .arg(v.dims[1])
                                 .arg(v.dims[2])
                                 .arg(QString::fromStdString(v.type))
                                 .arg(v.timeSteps > 1
                                          ? QObject::tr(", %1 time steps").arg(v.timeSteps)
                                          : QString())
                                 .arg(v.packed ? QObject::tr(", packed") : QString());
      }
      out.text =
          QObject::tr("%1\nNetCDF, %2 on disk, %3 volume variable(s): double-click one to open it")
              .arg(fi.fileName(), locale.formattedDataSize(fi.size()))
              .arg(out.datasets.size());
      return out;
    }
    if (isHdf5File(p)) {
      for (const Hdf5DatasetInfo& d : listHdf5Datasets(p)) {
        out.datasets << QString::fromStdString(d.path);
        out.datasetLabels << QObject::tr("%1   %2 x %3 x %4  %5%6%7")
                                 .arg(QString::fromStdString(d.path))
                                 .arg(d.dims[0])
                                 .arg(d.dims[1])
                                 .arg(d.dims[2])
                                 .arg(QString::fromStdString(d.type))
                                 .arg(d.rank == 4 ? QObject::tr(", %1 time steps").arg(d.timeSteps)
                                                  : QString())
                                 .arg(d.compression.empty()
                                          ? QString()
                                          : ", " + QString::fromStdString(d.compression));
      }
      out.text =
          QObject::tr("%1\nHDF5, %2 on disk, %3 volume dataset(s): double-click one to open it")
              .arg(fi.fileName(), locale.formattedDataSize(fi.size()))
              .arg(out.datasets.size());
      return out;
    }
    if ((fi.isDir() && isDicomFolder(p)) || (!fi.isDir() && isDicomFile(p))) {
      // Every series, with the patient and study: double-click one to open it.
      for (const DicomSeries& d : listDicomSeries(p)) {
        out.datasets << QString::fromStdString(d.uid);
        out.datasetLabels << QObject::tr("%1  %2  %3  %4  %5 x %6, %7 slices%8")
                                 .arg(QString::fromStdString(d.patientName),
                                      QString::fromStdString(d.study),
                                      QString::fromStdString(d.description),
                                      QString::fromStdString(d.modality))
                                 .arg(d.dims[0])
                                 .arg(d.dims[1])
                                 .arg(d.slices)
                                 .arg(d.problem.empty()
                                          ? ", " + QString::fromStdString(d.orientation)
                                          : QObject::tr(" (cannot be read)"));
      }
      out.text = QObject::tr("%1\nDICOM, %2 series: double-click one to open it")
                     .arg(fi.fileName())
                     .arg(out.datasets.size());
      return out;
    }
    if (needsRawLayout(p)) {
      // No header: say what the name suggests, and that opening asks for the layout.
      const RawDescriptor d = suggestRawLayout(p, std::uint64_t(fi.size()));
      const bool fits =
          checkRawSize(d, std::uint64_t(fi.size())).neededBytes == std::uint64_t(fi.size());
      out.text = QObject::tr(
                     "%1\nRaw data without a header, %2 on disk%3\nDouble-click to give "
                     "its layout.")
                     .arg(fi.fileName(), locale.formattedDataSize(fi.size()))
                     .arg(fits ? QObject::tr("; it reads as %1 x %2 x %3 %4")
                                     .arg(d.dims[0])
                                     .arg(d.dims[1])
                                     .arg(d.dims[2])
                                     .arg(fileTypeName(d.type))
                               : QString());
      return out;
    }
    const VolumeHeader h = probeVolume(p);
    out.text =
        QObject::tr("%1\n%2, %3 x %4 x %5 %6 (%7 in memory)\nspacing %8 x %9 x %10\n%11 on disk%12")
            .arg(fi.fileName(), QString::fromStdString(h.format))
            .arg(h.dims[0])
            .arg(h.dims[1])
            .arg(h.dims[2])
            .arg(QString::fromStdString(h.fileType))
            .arg(locale.formattedDataSize(qint64(h.memoryBytes())))
            .arg(h.spacing.x, 0, 'g', 4)
            .arg(h.spacing.y, 0, 'g', 4)
            .arg(h.spacing.z, 0, 'g', 4)
            .arg(locale.formattedDataSize(fi.size()))
            .arg(h.compressed ? QObject::tr(", compressed") : QString());
  } catch (const std::exception& e) {
    out.text = QString::fromStdString(e.what());
  }
  return out;
}

void DatasetBrowser::showInfo(const FileInfo& fi) {
  info_->setText(fi.text);
  datasets_->clear();
  for (int i = 0; i < fi.datasets.size(); ++i) {
    auto* item = new QListWidgetItem(fi.datasetLabels[i], datasets_);
    item->setData(Qt::UserRole, fi.datasets[i]);
    item->setData(Qt::UserRole + 1, fi.path);
  }
  datasets_->setVisible(!fi.datasets.isEmpty());
  pending_.clear();
  emit infoShown();
}

}  // namespace voxplore::widgets
