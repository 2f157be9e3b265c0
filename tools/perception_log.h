// One JSON object per frame (JSON Lines): what the navigator saw and decided. The same schema
// is written by `roverloop replay` and `roverloop run`. Coordinates are pixels rounded to
// 1/1000; absent values (a cluster without a TTC) are null.
#pragma once

#include <nlohmann/json.hpp>

#include "nav/navigator.h"

namespace roverloop {

nlohmann::json perception_json(const nav::Decision& d);

}  // namespace roverloop
