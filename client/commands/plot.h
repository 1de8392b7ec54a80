// `tapsim plot RUN -o FILE.png|svg|pdf [--size WxH] [--dpi N]`: the standard figure of a run's results:
// phi (main and half-width windows) against epsilon with error bars, and,
// for models with arches, the number of arches and the mean arch size.
//
//   $ tapsim plot 12 -o phi.png
//   $ tapsim plot 12 -o phi.pdf --size 1200x700      # a talk's slide
#ifndef TAPSIM_CLIENT_COMMANDS_PLOT_H_
#define TAPSIM_CLIENT_COMMANDS_PLOT_H_

#include <string>

#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

struct PlotOptions {
  std::string run;
  std::string out;  // .png, .svg or .pdf
  std::string size;  // "WxH" in CSS pixels (1/96 in); empty: 800 x 420 a panel
  double dpi = 96;   // PNG resolution (image pixels = size * dpi / 96)
  CallOptions call;
  bool quiet = false;
};

// Exit 2 for a bad path, 1 when the run has no finished point yet or the
// file cannot be written.
int PlotCommand(const PlotOptions& options);
int PlotCommand(const PlotOptions& options, tapsim::v1::TapSim::StubInterface& stub);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_PLOT_H_
