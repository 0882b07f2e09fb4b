// A fresh temporary directory per test, removed afterwards.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

class TmpDir
{
public:
  TmpDir()
  {
    char pattern[] = "/tmp/drum_audio_test_XXXXXX";
    path_ = mkdtemp(pattern);
  }
  ~TmpDir() { std::filesystem::remove_all(path_); }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

private:
  std::string path_;
};
