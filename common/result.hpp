#pragma once
// Errors at module edges are values (DESIGN.md): Result<T> holds either a T or an Error with a readable message.
#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace kuupvo {

struct Error {
    std::string message;
};

inline Error make_error(std::string message) { return Error{std::move(message)}; }

template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design, as std::expected
    Result(Error error) : data_(std::move(error)) {}  // NOLINT

    bool ok() const { return std::holds_alternative<T>(data_); }
    explicit operator bool() const { return ok(); }

    T& value() & {
        assert(ok());
        return std::get<T>(data_);
    }
    const T& value() const& {
        assert(ok());
        return std::get<T>(data_);
    }
    T&& value() && {
        assert(ok());
        return std::get<T>(std::move(data_));
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const {
        assert(!ok());
        return std::get<Error>(data_);
    }
    /// The error's message, or an empty string when there is none (handy in test and log messages).
    std::string message() const { return ok() ? std::string() : error().message; }

private:
    std::variant<T, Error> data_;
};

template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : error_(std::move(error)) {}  // NOLINT

    bool ok() const { return !error_.has_value(); }
    explicit operator bool() const { return ok(); }
    const Error& error() const {
        assert(!ok());
        return *error_;
    }
    std::string message() const { return ok() ? std::string() : error().message; }

private:
    std::optional<Error> error_;
};

using Status = Result<void>;

}  // namespace kuupvo
