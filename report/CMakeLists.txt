# tapsim_report: what a result looks like outside the program. The contract
# CSV/JSON writers, figures (plots), packing pictures and the cairo file
# writer, used by the CLI and the REST face alike; it knows neither.
include(EmbedFiles)
# paper_values.json (what the paper shows and quotes) lives in the binary.
tapsim_embed_files(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/paper_values_data.cc
  HEADER report/paper_values_data.h
  NAMESPACE tapsim::report::embedded
  FILES paper_values.json ${CMAKE_CURRENT_SOURCE_DIR}/paper_values.json)

tapsim_cc_library(NAME tapsim_report
  SRCS
    ${CMAKE_CURRENT_BINARY_DIR}/paper_values_data.cc
    paper_values.cc
    reproduce_report.cc
    reproduce_writer.cc
    packing_picture.cc
    cairo_file.cc
    plot.cc
    plot_layout.cc
    results_format.cc
    text_file.cc
  HDRS
    paper_values.h
    paper_values_data.h
    reproduce_report.h
    reproduce_writer.h
    packing_picture.h
    cairo_file.h
    plot.h
    plot_layout.h
    results_format.h
    text_file.h
  DEPS tapsim_sim tapsim_proto absl::status absl::statusor
  PRIVATE_DEPS tapsim_wire tapsim_util absl::strings absl::str_format PkgConfig::CAIRO)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_report_test SRCS results_format_test.cc plot_test.cc
    reproduce_report_test.cc
    DEPS tapsim_report tapsim_wire PkgConfig::CAIRO PkgConfig::FONTCONFIG)
endif()
