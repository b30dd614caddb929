// The checks every command-line option of every executable shares: whole numbers that refuse a
// sign, a space or an overflow instead of wrapping, files that must be files, destinations that
// must take a write — each one rule, one message, used by the CLI and every service main.
#pragma once

#include <CLI/CLI.hpp>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace beliefguard::services {

/// `text` as a whole number in [min, max]: decimal digits only (no sign, space, 0x or exponent),
/// no overflow. nullopt and `why` ("'-1' is negative: expected …") otherwise.
std::optional<std::uint64_t> parse_whole_number(std::string_view text,
                                                std::uint64_t min,
                                                std::uint64_t max,
                                                std::string* why = nullptr);

/// A CLI11 transform doing parse_whole_number: the text is rewritten in its canonical decimal
/// form, so CLI11's own conversion (strtoull, base 0: "010" is 8, "-1" wraps) only ever sees a
/// plain number in range.
CLI::Validator whole_number(std::uint64_t min, std::uint64_t max);

/// The whole number an option's value holds: itself, or the element of an optional (an option
/// that may be absent) or of a vector (a repeatable one).
template <class V>
struct NumberOf {
  using type = V;
};
template <class T>
struct NumberOf<std::optional<T>> {
  using type = T;
};
template <class T>
struct NumberOf<std::vector<T>> {
  using type = T;
};

/// The one way to declare a numeric option: an unsigned value (or an optional or repeatable one)
/// in [min, max] (default: the type's whole range), parsed by whole_number.
template <class V, std::unsigned_integral T = typename NumberOf<V>::type>
CLI::Option* add_number_option(CLI::App& app,
                               const std::string& name,
                               V& value,
                               const std::string& help,
                               std::type_identity_t<T> min = 0,
                               std::type_identity_t<T> max = std::numeric_limits<T>::max()) {
  return app.add_option(name, value, help)->transform(whole_number(min, max));
}

/// "" if `path` names a file that can be read, else why not ("is a directory, not a file", "no
/// such file", "cannot be read: Permission denied").
std::string why_not_readable_file(const std::string& path);
/// "" if `path` can be written as a file (an existing file is opened for writing, not changed; a
/// new one must be creatable in an existing folder), else why not.
std::string why_not_writable_file(const std::string& path);
/// "" if files can be created in the folder `path` (an existing one is probed with a temporary
/// file; one to be created needs its nearest existing ancestor to be a writable folder), else why
/// not.
std::string why_not_writable_dir(const std::string& path);

/// CLI11 checks of the three above, for file options: `--trace DIR` is refused at parse time.
CLI::Validator readable_file();

/// `--search`: adds the option (factored | enumerate) to `cmd`, into `search`.
CLI::Option* add_search_option(CLI::App& cmd, std::string& search);
/// `--answer-in`: adds the option (callback | loop) to `cmd`, into `answer_in`.
CLI::Option* add_answer_in_option(CLI::App& cmd, std::string& answer_in);
/// `--namespace`: the ROS 2 namespace of every topic (transport/ros_names.hpp), checked against
/// ROS 2's naming rules, into `ros_namespace` (as given; normalized_namespace() strips the '/').
CLI::Option* add_namespace_option(CLI::App& cmd, std::string& ros_namespace);
CLI::Validator writable_file();
CLI::Validator writable_dir();

}  // namespace beliefguard::services
