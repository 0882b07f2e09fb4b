// The workspace's exceptions. Each library throws a type of its own, so that a caller catches the problems it
// expects, and every what() names the file, the parameter or the place, then the problem. One template is all of
// them: a library declares its type as
//   using TabError = drum_description::Error<struct TabErrorTag>;
#pragma once

#include <stdexcept>

namespace drum_description
{

template <class Tag>
class Error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

}  // namespace drum_description
