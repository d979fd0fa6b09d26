// Thread safety of shared objects: a Cml whose blocks change while other threads plan on it, a
// Controller that several threads reach with. Readers share, writers exclude; a thread that already
// holds an object's lock (a public reader called from another public method) does not take it again.
#pragma once

#include <shared_mutex>

namespace cmlarm {

/// A shared mutex that a value type can hold: copies and assignments get a fresh, unlocked mutex
/// (they copy the object's data, not who holds its lock).
class ObjectMutex {
 public:
  ObjectMutex() = default;
  ObjectMutex(const ObjectMutex&) {}
  ObjectMutex& operator=(const ObjectMutex&) { return *this; }

 private:
  friend class ReadLock;
  friend class WriteLock;
  std::shared_mutex m_;
};

namespace detail {
/// The object whose lock this thread holds (outermost lock only), so that nested calls do not re-lock.
inline thread_local const void* held_object = nullptr;
}  // namespace detail

/// Shared (reader) lock of `owner`'s mutex, unless this thread already holds it.
class ReadLock {
 public:
  ReadLock(const void* owner, ObjectMutex& m) : owner_(owner), m_(m), take_(detail::held_object != owner) {
    if (take_) {
      m_.m_.lock_shared();
      prev_ = detail::held_object;
      detail::held_object = owner_;
    }
  }
  ~ReadLock() {
    if (take_) {
      detail::held_object = prev_;
      m_.m_.unlock_shared();
    }
  }
  ReadLock(const ReadLock&) = delete;
  ReadLock& operator=(const ReadLock&) = delete;

 private:
  const void* owner_;
  ObjectMutex& m_;
  bool take_;
  const void* prev_ = nullptr;
};

/// Exclusive (writer) lock of `owner`'s mutex, unless this thread already holds it.
class WriteLock {
 public:
  WriteLock(const void* owner, ObjectMutex& m) : owner_(owner), m_(m), take_(detail::held_object != owner) {
    if (take_) {
      m_.m_.lock();
      prev_ = detail::held_object;
      detail::held_object = owner_;
    }
  }
  ~WriteLock() {
    if (take_) {
      detail::held_object = prev_;
      m_.m_.unlock();
    }
  }
  WriteLock(const WriteLock&) = delete;
  WriteLock& operator=(const WriteLock&) = delete;

 private:
  const void* owner_;
  ObjectMutex& m_;
  bool take_;
  const void* prev_ = nullptr;
};

}  // namespace cmlarm
