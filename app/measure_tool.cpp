#include "measure_tool.h"

namespace voxplore::app {

MeasureTool::MeasureTool(QObject* parent) : QObject(parent), probe_(new CursorProbe(this)) {
  connect(probe_, &CursorProbe::probed, this, [this](const Probe& p) {
    if (!picking_ || clicks_.empty()) return;
    picking_ = false;
    clicks_.pop_front();
    if (p.hit)
      place(p.world);
    else
      emit missed();
    next();
    emit progressChanged();
  });
}

void MeasureTool::clickView(std::shared_ptr<const Volume> volume, const FrameParams& frame, int px,
                            int py) {
  clicks_.push_back({std::nullopt, std::move(volume), frame, px, py});
  next();
  emit progressChanged();
}

void MeasureTool::clickPoint(glm::dvec3 p) {
  clicks_.push_back({p, nullptr, {}, 0, 0});
  next();
  emit progressChanged();
}

void MeasureTool::cancel() {
  const bool had = inProgress();
  probe_->cancel();  // the answer in flight is dropped
  picking_ = false;
  clicks_.clear();
  first_.reset();
  if (had) emit progressChanged();
}

void MeasureTool::next() {
  while (!picking_ && !clicks_.empty()) {
    Click& c = clicks_.front();
    if (!c.point) {
      picking_ = true;
      probe_->request(c.volume, c.frame, c.px, c.py);
      return;
    }
    const glm::dvec3 p = *c.point;
    clicks_.pop_front();
    place(p);
  }
}

void MeasureTool::place(glm::dvec3 p) {
  if (!first_) {
    first_ = p;
    return;
  }
  const Ruler r{*first_, p};
  first_.reset();
  emit rulerMade(r);
}

}  // namespace voxplore::app
