// Which thread count the step's parallel loops use, chosen by timing. The results are the same
// bits on any count (core/parallel.h), so the choice is only one of speed, and the fastest
// count changes: with the stage (a fill's few pairs do not pay for waking a second thread, a
// packing's thousand do) and, on a virtual machine, from hour to hour (how fast its cores pass
// data). Each cycle of `cycle` steps starts with two probes of `probe` steps, one on one
// thread and one on all `max` (the order alternating from cycle to cycle, so that a workload
// that grows or shrinks favours neither), and runs the rest on the faster.
#pragma once

namespace facet {

class ThreadTuner {
 public:
  ThreadTuner() = default;
  ThreadTuner(int max, int probe, int cycle) : max_(max), probe_(probe), cycle_(cycle) {}

  // Whether there is a choice to make.
  bool active() const { return max_ > 1; }
  // The thread count for the next step.
  int threads() const {
    if (at_ < probe_) return first() ? 1 : max_;
    if (at_ < 2 * probe_) return first() ? max_ : 1;
    return chosen_;
  }
  // The wall time of the step just taken (s), on threads().
  void stepped(double seconds) {
    if (at_ < 2 * probe_) (threads() == 1 ? one_ : all_) += seconds;
    steps_[threads() == 1 ? 0 : 1] += 1;
    if (++at_ == 2 * probe_) chosen_ = one_ <= all_ ? 1 : max_;
    if (at_ >= cycle_) {
      at_ = 0;
      ++cycles_;
      one_ = all_ = 0;
    }
  }
  // Steps taken on one thread and on `max`, since the start.
  long stepsOnOne() const { return steps_[0]; }
  long stepsOnAll() const { return steps_[1]; }
  int max() const { return max_; }

 private:
  bool first() const { return cycles_ % 2 == 0; }  // this cycle probes one thread first
  int max_ = 1, probe_ = 0, cycle_ = 1;
  long at_ = 0, cycles_ = 0;
  double one_ = 0, all_ = 0;  // the probes' wall times (s)
  int chosen_ = 1;
  long steps_[2] = {0, 0};
};

}  // namespace facet
