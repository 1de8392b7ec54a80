// The web dashboard's static files (web/: index.html, app.js, style.css and
// the vendored uPlot), embedded into the binary at build time, so the server
// needs nothing on disk and the browser nothing from outside.
//
// The .cc is generated in the build folder by tapsim_embed_files()
// (cmake/EmbedFiles.cmake, called by web/CMakeLists.txt, target
// tapsim_web_assets); editing a file under web/ regenerates it.
//
//   if (const web::EmbeddedFile* f = web::FindFile("app.js")) {
//     res.set_content(std::string(f->data), std::string(f->content_type));
//   }
//
// The REST face serves index.html at "/" and every file at "/static/<path>".
#ifndef TAPSIM_WEB_WEB_ASSETS_H_
#define TAPSIM_WEB_WEB_ASSETS_H_

#include <string_view>
#include <vector>

namespace tapsim::web {

struct EmbeddedFile {
  // The file's name, relative to /static/: "index.html", "uPlot.iife.min.js".
  std::string_view path;
  // Its MIME type for Content-Type, with "; charset=utf-8" for text.
  std::string_view content_type;
  // Its bytes, exactly as in the source tree. Static storage.
  std::string_view data;
};

// Every embedded file, sorted by path. Thread-safe; the data lives for the
// whole program.
const std::vector<EmbeddedFile>& Files();

// The file named `path` (no leading slash), or nullptr.
const EmbeddedFile* FindFile(std::string_view path);

}  // namespace tapsim::web

#endif  // TAPSIM_WEB_WEB_ASSETS_H_
