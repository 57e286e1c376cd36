// The sqlite "file:" URI of a database path, shared by the trial database and `sortie merge`
// (app/trials/campaign_merge.cc), which open files with URI parameters ("?mode=ro").
#pragma once

#include <filesystem>
#include <string>

namespace sortie::app {

// "file:" and the absolute `path`, with '?', '#', '%' and ' ' percent-encoded (sqlite would read
// them as the start of the query, of a fragment, or an escape); append the parameters to it.
inline std::string PercentEncodedFileUri(const std::filesystem::path& path) {
  const std::string absolute = std::filesystem::absolute(path).string();
  std::string uri = "file:";
  for (const char c : absolute) {
    if (c == '?' || c == '#' || c == '%' || c == ' ') {
      static constexpr char kHex[] = "0123456789ABCDEF";
      uri += '%';
      uri += kHex[(static_cast<unsigned char>(c) >> 4) & 0xf];
      uri += kHex[static_cast<unsigned char>(c) & 0xf];
    } else {
      uri += c;
    }
  }
  return uri;
}

}  // namespace sortie::app
