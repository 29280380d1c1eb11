#include "coplanar/core/error.h"

namespace coplanar {

void ThrowInputError(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

}  // namespace coplanar
