#include "vloc/pipeline/frame_feed.h"

#include <cstdio>
#include <cstring>

#include <opencv2/core.hpp>

namespace vloc::pipeline {

const char* FeedStatusName(FeedStatus status) {
  switch (status) {
    case FeedStatus::kFrame:
      return "frame";
    case FeedStatus::kUnreadable:
      return "unreadable";
    case FeedStatus::kOutOfOrder:
      return "out_of_order";
    case FeedStatus::kDropped:
      return "dropped";
  }
  return "unknown";
}

bool FedFrame::Injected(FaultKind kind) const {
  for (const FaultKind k : injected) {
    if (k == kind) return true;
  }
  return false;
}

std::optional<std::string> FrameFeed::InjectedReadFailure(size_t index, FedFrame* fed) const {
  const FrameRecord& record = sequence_.frame_record(index);
  if (faults_.Has(FaultKind::kMissing, index)) {
    fed->injected.push_back(FaultKind::kMissing);
    return record.left_path + ": image not found (injected)";
  }
  if (faults_.Has(FaultKind::kUnreadable, index)) {
    fed->injected.push_back(FaultKind::kUnreadable);
    return record.left_path + ": cannot decode the image (injected)";
  }
  if (faults_.Has(FaultKind::kMissingRight, index) && sequence_.sensor() != SensorType::kMono) {
    fed->injected.push_back(FaultKind::kMissingRight);
    const std::string& path =
        sequence_.sensor() == SensorType::kStereo ? record.right_path : record.depth_path;
    return path + ": image not found (injected)";
  }
  return std::nullopt;
}

void FrameFeed::ApplyImageFaults(FedFrame* fed) {
  Frame& frame = fed->frame;
  const size_t index = frame.index;
  if (faults_.Has(FaultKind::kFrozen, index) && !last_images_.left.empty()) {
    fed->injected.push_back(FaultKind::kFrozen);
    frame.left = last_images_.left.clone();
    frame.right = last_images_.right.clone();
    frame.depth = last_images_.depth.clone();
  } else {
    last_images_.left = frame.left.clone();
    last_images_.right = frame.right.clone();
    last_images_.depth = frame.depth.clone();
  }
  if (faults_.Has(FaultKind::kBlack, index)) {
    fed->injected.push_back(FaultKind::kBlack);
    MakeBlack(&frame.left);
    if (!frame.right.empty()) MakeBlack(&frame.right);
  }
  if (faults_.Has(FaultKind::kOverexposed, index)) {
    fed->injected.push_back(FaultKind::kOverexposed);
    MakeOverexposed(&frame.left);
    if (!frame.right.empty()) MakeOverexposed(&frame.right);
  }
}

namespace {

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  if (a.empty()) return true;
  if (!a.isContinuous() || !b.isContinuous()) return cv::norm(a, b, cv::NORM_INF) == 0.0;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

bool Uniform(const cv::Mat& image) {
  double low = 0.0, high = 0.0;
  cv::minMaxLoc(image.reshape(1), &low, &high);
  return low == high;
}

}  // namespace

bool FrameFeed::RepeatsTheLastImages(const Frame& frame) const {
  // A uniform image (black, saturated) repeats without a stalled driver behind it.
  return !previous_.left.empty() && SameBytes(frame.left, previous_.left) &&
         SameBytes(frame.right, previous_.right) && SameBytes(frame.depth, previous_.depth) &&
         !Uniform(frame.left);
}

FedFrame FrameFeed::Read(size_t index) {
  FedFrame fed;
  ReadInto(index, &fed);
  for (const FaultKind kind : fed.injected) ++counts_.injected[FaultKindName(kind)];
  return fed;
}

void FrameFeed::ReadInto(size_t index, FedFrame* fed) {
  fed->frame.index = index;
  fed->frame.timestamp_s = sequence_.timestamp_s(index) + faults_.TimeOffset(index);
  // time-jump marks the frame it starts at; the frames after it only carry its offset.
  for (const FaultKind kind : {FaultKind::kTimeJump, FaultKind::kTimeBack, FaultKind::kInterrupt,
                               FaultKind::kFatal}) {
    if (faults_.Has(kind, index)) fed->injected.push_back(kind);
  }
  if (faults_.Has(FaultKind::kDrop, index)) {
    fed->injected.push_back(FaultKind::kDrop);
    fed->status = FeedStatus::kDropped;
    fed->problem = "frame " + std::to_string(index) + ": dropped (injected)";
    ++counts_.dropped;
    return;
  }
  if (last_timestamp_s_ && !(fed->frame.timestamp_s > *last_timestamp_s_)) {
    char line[160];
    std::snprintf(line, sizeof(line),
                  "frame %zu: timestamp %.6f s is not after the previous frame's %.6f s; skipped",
                  index, fed->frame.timestamp_s, *last_timestamp_s_);
    fed->status = FeedStatus::kOutOfOrder;
    fed->problem = line;
    ++counts_.out_of_order;
    return;
  }
  last_timestamp_s_ = fed->frame.timestamp_s;
  std::optional<std::string> failure = InjectedReadFailure(index, fed);
  if (!failure) {
    Result<Frame> frame = sequence_.LoadFrame(index);
    if (frame.ok()) {
      const double timestamp_s = fed->frame.timestamp_s;
      fed->frame = std::move(frame).value();
      fed->frame.timestamp_s = timestamp_s;
      ApplyImageFaults(fed);
      if (RepeatsTheLastImages(fed->frame)) {
        fed->status = FeedStatus::kUnreadable;
        fed->problem = "frame " + std::to_string(index) +
                       ": the same images as the frame before (a stalled camera)";
        fed->frame.left.release();
        fed->frame.right.release();
        fed->frame.depth.release();
        ++counts_.repeated;
        ++counts_.unreadable;
        return;
      }
      previous_.left = fed->frame.left.clone();
      previous_.right = fed->frame.right.clone();
      previous_.depth = fed->frame.depth.clone();
      return;
    }
    failure = frame.status().message();
  }
  fed->status = FeedStatus::kUnreadable;
  fed->problem = "frame " + std::to_string(index) + ": " + *failure;
  ++counts_.unreadable;
}

}  // namespace vloc::pipeline
