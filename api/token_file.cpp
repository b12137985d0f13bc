#include "api/token_file.hpp"

#include <fstream>

namespace gaitopt::api {

std::string readTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ApiError("not_found", path, "token file " + path + ": cannot read it");
  std::string token;
  std::getline(in, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t'))
    token.pop_back();
  if (token.empty())
    throw ApiError("invalid_token", path, "token file " + path + ": its first line is empty");
  return token;
}

}  // namespace gaitopt::api
