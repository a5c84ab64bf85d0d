#include "learning/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/text.h"

namespace amm {

namespace {
constexpr std::string_view kMagic{"AMMMODEL", 8};

void write_def(ByteWriter& w, const NnqlDef& d) {
  w.f64(d.alpha);
  w.f64(d.gamma);
  w.f64(d.rho);
  w.f64(d.rho_insert);
  w.f64(d.q0);
  w.f64(d.epsilon_slope);
  w.f64(d.epsilon_offset);
  w.u32(static_cast<std::uint32_t>(d.epochs));
  w.u8(d.fast_index ? 1 : 0);
}

NnqlDef read_def(ByteReader& r) {
  NnqlDef d;
  d.alpha = r.f64();
  d.gamma = r.f64();
  d.rho = r.f64();
  d.rho_insert = r.f64();
  d.q0 = r.f64();
  d.epsilon_slope = r.f64();
  d.epsilon_offset = r.f64();
  const std::uint32_t epochs = r.u32();
  if (epochs < 1 || epochs > 1000) throw FormatError("epochs " + std::to_string(epochs) + " outside [1, 1000]");
  d.epochs = static_cast<int>(epochs);
  const std::uint8_t fast = r.u8();
  if (fast > 1) throw FormatError("fast index flag " + std::to_string(fast) + " is neither 0 nor 1");
  d.fast_index = fast != 0;
  // The scenario loader's ranges (docs/SCENARIOS.md, nnql); NaN fails every test.
  const auto in = [](const char* what, double v, double lo, double hi, bool open_lo = false) {
    if (!(open_lo ? v > lo : v >= lo) || !(v <= hi)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "NNQL parameter %s = %g outside %c%g, %g]", what, v, open_lo ? '(' : '[', lo, hi);
      throw FormatError(buf);
    }
  };
  in("alpha", d.alpha, 0, 1);
  in("gamma", d.gamma, 0, 1);
  in("rho", d.rho, 0, 64);
  in("rho_insert", d.rho_insert, 0, 64);
  in("q0", d.q0, -1e9, 1e9);
  in("epsilon_slope", d.epsilon_slope, 0, 1e9);
  in("epsilon_offset", d.epsilon_offset, 0, 1e9, true);
  return d;
}

constexpr std::size_t kHeadBytes = 8 + 4 + 8;  // magic, version, scenario hash

// Magic, version and scenario hash of the first kHeadBytes (or fewer) bytes.
void check_head(std::string_view bytes, std::uint64_t scenario_hash,
                const std::function<ModelError(const std::string&)>& fail) {
  if (!envelope_magic_ok(bytes, kMagic)) throw fail("not an amm model (bad magic; expected \"AMMMODEL\")");
  if (bytes.size() < kHeadBytes) throw fail("truncated");
  const std::uint32_t version = envelope_version(bytes);
  if (version < 1 || version > kModelFormatVersion)
    throw fail("format version " + std::to_string(version) + ", this amm reads versions 1 to " +
               std::to_string(kModelFormatVersion));
  std::uint64_t hash = 0;
  for (int i = 7; i >= 0; --i) hash = (hash << 8) | static_cast<unsigned char>(bytes[12 + static_cast<std::size_t>(i)]);
  if (hash != scenario_hash)
    throw fail("trained for another scenario (hash " + hex(hash) + ", this scenario " + hex(scenario_hash) + ")");
}

// The bytes of one RRF state at most (entry count, `top` entries of class and rank).
std::uint64_t rrf_item_bytes(int top) { return 1 + 5 * static_cast<std::uint64_t>(top); }

bool same(const NnqlDef& a, const NnqlDef& b) {
  return a.alpha == b.alpha && a.gamma == b.gamma && a.rho == b.rho && a.rho_insert == b.rho_insert && a.q0 == b.q0 &&
         a.epsilon_slope == b.epsilon_slope && a.epsilon_offset == b.epsilon_offset && a.epochs == b.epochs &&
         a.fast_index == b.fast_index && a.ground == b.ground &&
         (a.ground == NnqlGround::None || a.ground_range == b.ground_range);
}
}  // namespace

std::uint64_t max_model_bytes(const ModelExpectation& e) {
  if (e.max_items == 0) return 0;
  const std::uint64_t k = static_cast<std::uint64_t>(std::max(e.vpr.classes, 0));
  const std::uint64_t classes =
      e.kind == StateKind::Rrf ? 64 + k * (e.vpr.engine == PlaceEngine::KMajority ? 8 : 64 * 4) : 0;
  const std::uint64_t item = (e.kind == StateKind::Code ? 8 : rrf_item_bytes(e.rrf.top)) + 8;
  // header, method (<= 256), kind, ICS, NNQL, ground, top, classes, engines, memories, checksum
  const std::uint64_t engines = static_cast<std::uint64_t>(std::max(e.actions, 0)) * ground_values(e.nnql.ground);
  return 1024 + classes + 8 * engines + item * e.max_items;
}

std::string serialize_model(const NnqlModel& model, std::uint64_t scenario_hash) {
  const NnqlPlanner& p = *model.planner;
  const bool ground = p.def().ground != NnqlGround::None;
  ByteWriter w = begin_envelope(kMagic, ground ? 2 : 1);  // core/binary_io.h
  w.u64(scenario_hash);
  w.str(model.method);
  w.u32(static_cast<std::uint32_t>(p.kind()));
  w.u32(static_cast<std::uint32_t>(model.ics));
  write_def(w, p.def());
  if (ground) {
    w.u32(static_cast<std::uint32_t>(p.def().ground));
    w.f64(p.def().ground_range);
  }
  w.u32(static_cast<std::uint32_t>(p.rrf_def().top));
  const std::string classes = model.recognizer ? serialize_place_classes(model.recognizer->classes()) : std::string();
  w.u64(classes.size());
  w.bytes(classes);
  const QMemory& mem = p.memory();
  w.u32(static_cast<std::uint32_t>(mem.actions()));
  for (int a = 0; a < mem.actions(); ++a) {
    const ActionMemory& m = mem.action(a);
    w.u64(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
      const auto id = static_cast<std::int32_t>(i);
      if (p.kind() == StateKind::Code) {
        w.u64(m.codes()->state(id));
      } else {
        const Rrf& rrf = m.rrfs()->state(id);
        w.u8(static_cast<std::uint8_t>(rrf.entries.size()));
        for (const RrfEntry& e : rrf.entries) {
          w.i32(e.cls);
          w.u8(static_cast<std::uint8_t>(e.rank));
        }
      }
      w.f64(m.q[i]);
    }
  }
  return seal_envelope(w);
}

NnqlModel deserialize_model(std::string_view bytes, const std::string& name, std::uint64_t scenario_hash,
                            const ModelExpectation* expect) {
  const std::function<ModelError(const std::string&)> fail = [&](const std::string& what) {
    return ModelError("model file " + name + ": " + what);
  };
  check_head(bytes.substr(0, std::min(bytes.size(), kHeadBytes)), scenario_hash, fail);
  try {
    ByteReader r(bytes.substr(kMagic.size()));
    const std::uint32_t version = r.u32();  // checked
    if (bytes.size() < kMagic.size() + 12 + 8) throw fail("truncated");
    if (envelope_stored_checksum(bytes) != envelope_computed_checksum(bytes))
      throw fail("checksum mismatch (the file is damaged or truncated)");
    r.u64();  // the scenario hash, checked
    NnqlModel model;
    model.method = r.str(256);
    if (model.method.empty() ||
        model.method.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      throw fail("the method name is not a method name");
    const std::uint32_t kind = r.u32();
    if (kind > 1) throw fail("unknown state kind " + std::to_string(kind));
    const std::uint32_t ics = r.u32();
    if (ics > 2) throw fail("unknown ICS mode " + std::to_string(ics));
    model.ics = static_cast<IcsMode>(ics);
    NnqlDef def = read_def(r);
    if (version >= 2) {
      const std::uint32_t ground = r.u32();
      if (ground < 1 || ground > 3) throw fail("unknown ground feature " + std::to_string(ground));
      def.ground = static_cast<NnqlGround>(ground);
      def.ground_range = r.f64();
      if (!(def.ground_range >= 1 && def.ground_range <= 1000))
        throw fail("ground range " + format_number(def.ground_range) + " outside [1, 1000]");
    }
    const std::uint32_t top = r.u32();
    if (top < 1 || top > static_cast<std::uint32_t>(kMaxRrfRank)) throw fail("bad RRF top " + std::to_string(top));
    RrfDef rrf;
    rrf.top = static_cast<int>(top);
    if (expect) {
      if (model.method != expect->method)
        throw fail("holds method '" + model.method + "', the scenario asks for '" + expect->method + "'");
      if (static_cast<StateKind>(kind) != expect->kind)
        throw fail("state kind " + std::to_string(kind) + " does not match method '" + expect->method + "'");
      if (model.ics != expect->ics)
        throw fail("ICS mode " + std::to_string(ics) + " does not match method '" + expect->method + "'");
      if (!same(def, expect->nnql)) throw fail("its NNQL parameters differ from the scenario's");
      if (rrf.top != expect->rrf.top) throw fail("its RRF top differs from the scenario's");
    }
    const std::uint64_t classes_len = r.u64();
    if (classes_len > r.remaining()) throw fail("truncated place classes");
    if (static_cast<StateKind>(kind) == StateKind::Code && classes_len > 0)
      throw fail("place classes in a code-state model");
    if (classes_len > 0) {
      model.recognizer = std::make_unique<KMeansPlaceRecognizer>(
          deserialize_place_classes(r.bytes(static_cast<std::size_t>(classes_len)), name));
    }
    if (static_cast<StateKind>(kind) == StateKind::Rrf && !model.recognizer)
      throw fail("RRF states without place classes");
    if (model.recognizer) {
      // Centres of 0/1 bit vectors are means in [0, 1] (faiss splits an empty cluster by
      // scaling a centre by 1 +- 1/1024); far outside, the distances overflow.
      const PlaceClasses& pc = model.recognizer->classes();
      for (const float f : pc.centres)
        if (!(f >= -0.5f && f <= 1.5f))
          throw fail("a place-class centre of " + format_number(f) + ", outside [-0.5, 1.5]");
      if (expect) {
        if (pc.engine != expect->vpr.engine)
          throw fail(std::string("its place classes are ") + place_engine_name(pc.engine) + ", the scenario asks for " +
                     place_engine_name(expect->vpr.engine));
        if (pc.size() > expect->vpr.classes)
          throw fail("it has " + std::to_string(pc.size()) + " place classes, more than vpr.classes (" +
                     std::to_string(expect->vpr.classes) + ")");
      }
    }
    const std::uint32_t engines = r.u32();
    const auto values = static_cast<std::uint32_t>(ground_values(def.ground));
    if (engines == 0 || engines > 100000 || engines % values != 0)
      throw fail("bad memory count " + std::to_string(engines) + " (" + std::to_string(values) +
                 " per action with ground feature " + nnql_ground_name(def.ground) + ")");
    const std::uint32_t actions = engines / values;
    if (expect && static_cast<int>(actions) != expect->actions)
      throw fail("has " + std::to_string(actions) + " action memories, the scenario's action set has " +
                 std::to_string(expect->actions));
    model.planner = std::make_unique<NnqlPlanner>(model.method, def, static_cast<StateKind>(kind),
                                                  static_cast<int>(actions), model.recognizer.get(), rrf);
    const int classes = model.recognizer ? model.recognizer->num_classes() : 0;
    // An RRF holds the top min(top, classes) classes with the ranks 1..n once each.
    const int max_entries = std::min(rrf.top, classes);
    std::uint64_t total_items = 0;
    std::vector<std::uint8_t> rank_seen;
    for (std::uint32_t a = 0; a < engines; ++a) {
      ActionMemory& m = model.planner->memory().action(static_cast<int>(a));
      const std::uint64_t items = r.u64();
      if (items > r.remaining()) throw fail("truncated action memory");
      total_items += items;
      if (expect && expect->max_items > 0 && total_items > expect->max_items)
        throw fail("its memories hold more than " + std::to_string(expect->max_items) +
                   " items, the training steps of the scenario (at most one item a step)");
      for (std::uint64_t i = 0; i < items; ++i) {
        NnqlState s;
        if (static_cast<StateKind>(kind) == StateKind::Code) {
          s.code = r.u64();
        } else {
          const std::uint8_t n = r.u8();
          if (n > max_entries)
            throw fail("an RRF with " + std::to_string(n) + " entries (RRF top " + std::to_string(rrf.top) + ", " +
                       std::to_string(classes) + " place classes)");
          rank_seen.assign(static_cast<std::size_t>(n) + 1, 0);
          for (std::uint8_t e = 0; e < n; ++e) {
            RrfEntry entry;
            entry.cls = r.i32();
            entry.rank = r.u8();
            if (entry.cls < 0 || entry.cls >= classes || entry.rank < 1 || entry.rank > n) {
              throw fail("an RRF entry out of range (class " + std::to_string(entry.cls) + ", rank " +
                         std::to_string(entry.rank) + " of " + std::to_string(n) + ")");
            }
            if (rank_seen[static_cast<std::size_t>(entry.rank)]++)
              throw fail("an RRF with rank " + std::to_string(entry.rank) + " twice");
            if (!s.rrf.entries.empty() && s.rrf.entries.back().cls >= entry.cls) throw fail("RRF entries out of order");
            s.rrf.entries.push_back(entry);
          }
        }
        const double q = r.f64();
        if (!std::isfinite(q)) throw fail("a q value that is not finite");
        m.insert(s, q);
      }
    }
    if (r.remaining() != 8) throw fail("unexpected bytes after the memories");
    return model;
  } catch (const FormatError& e) {
    throw fail(e.what());
  } catch (const VprError& e) {
    throw fail(e.what());
  }
}

void save_model(const std::string& path, const NnqlModel& model, std::uint64_t scenario_hash) {
  write_file_atomic(path, serialize_model(model, scenario_hash));
}

NnqlModel load_model(const std::string& path, std::uint64_t scenario_hash, const ModelExpectation* expect) {
  // An unreadable file is the IoError of read_file(), unchanged. The header and the
  // size first: a file that is not this scenario's model is not read whole.
  const FileHead head = read_file_head(path, kHeadBytes, kMaxModelBytes);
  const std::function<ModelError(const std::string&)> fail = [&](const std::string& what) {
    return ModelError("model file " + path + ": " + what);
  };
  check_head(head.bytes, scenario_hash, fail);
  if (expect) {
    const std::uint64_t cap = max_model_bytes(*expect);
    if (cap > 0 && head.size > cap)
      throw fail(std::to_string(head.size) + " bytes, more than a model of this scenario can have (" +
                 std::to_string(cap) + ")");
  }
  return deserialize_model(read_file(path, kMaxModelBytes), path, scenario_hash, expect);
}

}  // namespace amm
