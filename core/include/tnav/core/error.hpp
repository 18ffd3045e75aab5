#pragma once
/// @file
/// The one exception hierarchy of tnav. Every message is meant for the user: it names the file,
/// line, field or option, the value found and what was expected.

#include <stdexcept>
#include <string>

namespace tnav
{

/// Base of every exception tnav throws. The CLI prints `tnav: error: <what()>` and exits 1.
class Error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// A value that could not be parsed or lies outside its domain (a field of a file, a number in a
/// list). The message names the field, the value and what was expected.
class ParseError : public Error
{
public:
  using Error::Error;
};

/// The command line itself is wrong (a missing option, a bad value given to an option). The CLI
/// exits 2 for these.
class UsageError : public Error
{
public:
  using Error::Error;
};

} // namespace tnav
