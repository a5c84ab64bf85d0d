// Exact radius search over NNQL memory states.
//
// Promise: every index returns exactly the ids of the stored states within the radius
// of the query (the same set as a linear scan), in ascending id order; ids are given
// out 0, 1, 2, ... in insertion order. query() is safe from several threads at once
// (while nothing is added). Two state kinds, each with a brute-force
// reference and a fast engine behind one interface:
//   64-bit LMD codes under Hamming distance: BruteForceCodeIndex, MultiIndexCodeIndex
//     (3 disjoint substrings hashed: any code within distance 2 equals the query on one
//     of them, by pigeonhole; radius > 2 falls back to a scan, still exact);
//   sparse RRFs under L1 (in exact units, vpr/rrf.h): BruteForceRrfIndex,
//     InvertedRrfIndex (posting lists per (class, rank): only the (query rank, item
//     rank) pairs without which no state can be within the radius are read; the proof
//     is a maximum-weight matching, docs/VPR.md "Radius index"), and ClassListRrfIndex,
//     its predecessor kept as a baseline (posting lists per class: a state within the
//     radius must share one of the query's best classes whose reciprocal ranks add up
//     past the radius; a query lighter than the radius falls back to a scan).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "vpr/rrf.h"

namespace amm {

class CodeIndex {
 public:
  virtual ~CodeIndex() = default;
  virtual std::int32_t add(std::uint64_t code) = 0;
  virtual void query(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const = 0;
  virtual std::size_t size() const = 0;
  virtual std::uint64_t state(std::int32_t id) const = 0;
  virtual std::size_t bytes() const = 0;
};

class RrfIndex {
 public:
  virtual ~RrfIndex() = default;
  virtual std::int32_t add(const Rrf& rrf) = 0;
  // `radius_units`: the L1 radius times kRrfUnit.
  virtual void query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const = 0;
  // Appends to `out` the ids from `first` on within the radius, ascending (each stored
  // state tested in turn: for the few appended since a query).
  virtual void query_from(const Rrf& rrf, std::int64_t radius_units, std::int32_t first,
                          std::vector<std::int32_t>& out) const = 0;
  virtual std::size_t size() const = 0;
  virtual const Rrf& state(std::int32_t id) const = 0;
  virtual std::size_t bytes() const = 0;
};

// The stored states shared by both engines of a kind (ids are indices).
class StoredCodes : public CodeIndex {
 public:
  std::size_t size() const override { return codes_.size(); }
  std::uint64_t state(std::int32_t id) const override { return codes_[static_cast<std::size_t>(id)]; }

 protected:
  std::int32_t store(std::uint64_t code);
  void scan(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const;
  std::size_t stored_bytes() const { return codes_.capacity() * sizeof(std::uint64_t); }
  std::vector<std::uint64_t> codes_;
};

class StoredRrfs : public RrfIndex {
 public:
  void query_from(const Rrf& rrf, std::int64_t radius_units, std::int32_t first,
                  std::vector<std::int32_t>& out) const override;  // by l1_units
  std::size_t size() const override { return states_.size(); }
  const Rrf& state(std::int32_t id) const override { return states_[static_cast<std::size_t>(id)]; }

 protected:
  std::int32_t store(const Rrf& rrf);
  void scan(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const;
  std::size_t stored_bytes() const;
  std::vector<Rrf> states_;
};

class BruteForceCodeIndex final : public StoredCodes {
 public:
  std::int32_t add(std::uint64_t code) override { return store(code); }
  void query(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const override { scan(code, radius, out); }
  std::size_t bytes() const override { return stored_bytes(); }
};

class MultiIndexCodeIndex final : public StoredCodes {
 public:
  std::int32_t add(std::uint64_t code) override;
  void query(std::uint64_t code, int radius, std::vector<std::int32_t>& out) const override;
  std::size_t bytes() const override;

 private:
  static std::uint32_t part(std::uint64_t code, int k);
  std::unordered_map<std::uint32_t, std::vector<std::int32_t>> tables_[3];
};

class BruteForceRrfIndex final : public StoredRrfs {
 public:
  std::int32_t add(const Rrf& rrf) override { return store(rrf); }
  void query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const override {
    scan(rrf, radius_units, out);
  }
  std::size_t bytes() const override { return stored_bytes(); }
};

// Posting lists per class (the engine before InvertedRrfIndex; benchmarks and tests).
class ClassListRrfIndex final : public StoredRrfs {
 public:
  std::int32_t add(const Rrf& rrf) override;
  void query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const override;
  std::size_t bytes() const override;

 private:
  std::unordered_map<std::int32_t, std::vector<std::int32_t>> postings_;  // class -> ids
};

// Which (query rank, item rank) posting lists a query of ranks 1..query_size must read
// so that every item of ranks 1..item_size within `radius_units` is in one of them
// (docs/VPR.md "Radius index"). `scan_all`: no such set exists (an item sharing no
// class can be inside), read every item.
struct RrfVisitPlan {
  bool scan_all = false;
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;  // (query rank, item rank), from 1
  std::int64_t bound_units = 0;  // the largest sum of min(1/j, 1/r) over matchings avoiding `pairs`
};
RrfVisitPlan plan_rrf_visits(int query_size, int item_size, std::int64_t radius_units);
// The maximum over matchings of query ranks 1..query_size with item ranks 1..item_size,
// avoiding the pairs marked in `visited` (row-major, query_size x item_size), of the sum
// of min(1/j, 1/r), in units (an exact assignment problem; for tests and plans).
std::int64_t rrf_matching_bound(int query_size, int item_size, const std::vector<unsigned char>& visited);

// Posting lists per (class, rank) for the states whose ranks are 1..k (what make_rrf
// gives), grouped by k; any other state is scanned.
class InvertedRrfIndex final : public StoredRrfs {
 public:
  std::int32_t add(const Rrf& rrf) override;
  void query(const Rrf& rrf, std::int64_t radius_units, std::vector<std::int32_t>& out) const override;
  // From the rows of the groups (the query's table built once), not by l1_units.
  void query_from(const Rrf& rrf, std::int64_t radius_units, std::int32_t first,
                  std::vector<std::int32_t>& out) const override;
  std::size_t bytes() const override;

 private:
  struct Posting {
    std::uint64_t signature;  // bit (c mod 64) for each class c of the row
    std::int32_t row;         // in the group
  };
  struct Group {
    std::vector<std::int32_t> ids;      // state ids of the group, ascending
    std::vector<std::int32_t> classes;  // k per state: the class at rank 1, 2, ..., k
    bool small_classes = true;          // every class in 0..63
    // (class, rank) -> the group's rows holding that class at that rank.
    std::unordered_map<std::uint64_t, std::vector<Posting>> postings;
  };
  std::vector<Group> groups_;                                 // index k (1..kMaxRrfRank); empty groups unused
  std::vector<std::int32_t> irregular_;                       // ids of states that are not ranks 1..k
  std::vector<std::pair<std::int32_t, std::int32_t>> where_;  // per id: (k, row), k = -1 irregular
};

// Total reciprocal-rank mass of an RRF, in units.
std::int64_t rrf_mass_units(const Rrf& rrf);

}  // namespace amm
