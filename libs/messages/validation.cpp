#include "messages/validation.hpp"

namespace qvsim::messages {

std::string_view reason_name(Reason reason) {
  switch (reason) {
    case Reason::ok:
      return "ok";
    case Reason::bad_header:
      return "bad_header";
    case Reason::bad_timestamp:
      return "bad_timestamp";
    case Reason::non_finite:
      return "non_finite";
    case Reason::not_unit_quaternion:
      return "not_unit_quaternion";
    case Reason::out_of_range:
      return "out_of_range";
    case Reason::bad_covariance:
      return "bad_covariance";
    case Reason::unknown_code:
      return "unknown_code";
    case Reason::bad_text:
      return "bad_text";
    case Reason::bad_size:
      return "bad_size";
    case Reason::inconsistent:
      return "inconsistent";
    case Reason::malformed:
      return "malformed";
  }
  return "unknown_reason";
}

}  // namespace qvsim::messages
