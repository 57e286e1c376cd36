// The console page, built at build time (app/console/CMakeLists.txt): web/console.html and
// web/console.js bundled by esbuild with the npm packages of web/package-lock.json, embedded in
// the executable. Nothing is fetched at run time.
#pragma once

#include <string_view>

namespace sortie::console {

std::string_view ConsolePageHtml();
std::string_view ConsolePageScript();

}  // namespace sortie::console
