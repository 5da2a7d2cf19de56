// Turns HDF5's printing of its error stack off for its lifetime and restores what was there, so
// that a reader's failures reach the caller as a Status (with the stack's text where it helps)
// rather than on stderr, and a caller's own handler survives the call.
#pragma once

#include <hdf5.h>

namespace pdsfem::io {

class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

}  // namespace pdsfem::io
