#include "agent/model.h"

#include "core/atomic_file.h"
#include "core/binary_io.h"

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
  d.epochs = static_cast<int>(r.u32());
  d.fast_index = r.u8() != 0;
  return d;
}
}  // namespace

std::string serialize_model(const NnqlModel& model, std::uint64_t scenario_hash) {
  const NnqlPlanner& p = *model.planner;
  ByteWriter w;
  w.bytes(kMagic);
  w.u32(kModelFormatVersion);
  w.u64(scenario_hash);
  w.str(model.method);
  w.u32(static_cast<std::uint32_t>(p.kind()));
  w.u32(static_cast<std::uint32_t>(model.ics));
  write_def(w, p.def());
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
  w.u64(fnv1a64(w.data()));
  return std::move(w.data());
}

NnqlModel deserialize_model(std::string_view bytes, const std::string& name, std::uint64_t scenario_hash) {
  auto fail = [&](const std::string& what) -> ModelError { return ModelError("model file " + name + ": " + what); };
  if (bytes.size() < kMagic.size() || bytes.substr(0, kMagic.size()) != kMagic) {
    throw fail("not an amm model (bad magic; expected \"AMMMODEL\")");
  }
  try {
    ByteReader r(bytes.substr(kMagic.size()));
    const std::uint32_t version = r.u32();
    if (version != kModelFormatVersion) {
      throw fail("format version " + std::to_string(version) + ", this amm reads version " +
                 std::to_string(kModelFormatVersion));
    }
    if (bytes.size() < kMagic.size() + 12 + 8) throw fail("truncated");
    const std::uint64_t stored = ByteReader(bytes.substr(bytes.size() - 8)).u64();
    if (stored != fnv1a64(bytes.substr(0, bytes.size() - 8))) throw fail("checksum mismatch (the file is damaged or truncated)");
    const std::uint64_t hash = r.u64();
    if (hash != scenario_hash) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "trained for another scenario (hash %016llx, this scenario %016llx)",
                    static_cast<unsigned long long>(hash), static_cast<unsigned long long>(scenario_hash));
      throw fail(buf);
    }
    NnqlModel model;
    model.method = r.str(256);
    const std::uint32_t kind = r.u32();
    if (kind > 1) throw fail("unknown state kind " + std::to_string(kind));
    const std::uint32_t ics = r.u32();
    if (ics > 2) throw fail("unknown ICS mode " + std::to_string(ics));
    model.ics = static_cast<IcsMode>(ics);
    const NnqlDef def = read_def(r);
    RrfDef rrf;
    rrf.top = static_cast<int>(r.u32());
    if (rrf.top < 1 || rrf.top > kMaxRrfRank) throw fail("bad RRF top " + std::to_string(rrf.top));
    const std::uint64_t classes_len = r.u64();
    if (classes_len > r.remaining()) throw fail("truncated place classes");
    if (classes_len > 0) {
      model.recognizer = std::make_unique<KMeansPlaceRecognizer>(
          deserialize_place_classes(r.bytes(static_cast<std::size_t>(classes_len)), name));
    }
    if (static_cast<StateKind>(kind) == StateKind::Rrf && !model.recognizer) throw fail("RRF states without place classes");
    const std::uint32_t actions = r.u32();
    if (actions == 0 || actions > 100000) throw fail("bad action count " + std::to_string(actions));
    model.planner = std::make_unique<NnqlPlanner>(model.method, def, static_cast<StateKind>(kind),
                                                  static_cast<int>(actions), model.recognizer.get(), rrf);
    const int classes = model.recognizer ? model.recognizer->num_classes() : 0;
    for (std::uint32_t a = 0; a < actions; ++a) {
      ActionMemory& m = model.planner->memory().action(static_cast<int>(a));
      const std::uint64_t items = r.u64();
      if (items > r.remaining()) throw fail("truncated action memory");
      for (std::uint64_t i = 0; i < items; ++i) {
        NnqlState s;
        if (static_cast<StateKind>(kind) == StateKind::Code) {
          s.code = r.u64();
        } else {
          const std::uint8_t n = r.u8();
          if (n > kMaxRrfRank) throw fail("an RRF with " + std::to_string(n) + " entries");
          for (std::uint8_t e = 0; e < n; ++e) {
            RrfEntry entry;
            entry.cls = r.i32();
            entry.rank = r.u8();
            if (entry.cls < 0 || entry.cls >= classes || entry.rank < 1 || entry.rank > kMaxRrfRank) {
              throw fail("an RRF entry out of range");
            }
            if (!s.rrf.entries.empty() && s.rrf.entries.back().cls >= entry.cls) throw fail("RRF entries out of order");
            s.rrf.entries.push_back(entry);
          }
        }
        m.insert(s, r.f64());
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

NnqlModel load_model(const std::string& path, std::uint64_t scenario_hash) {
  std::string bytes;
  try {
    bytes = read_file(path);
  } catch (const IoError& e) {
    throw ModelError(e.what());
  }
  return deserialize_model(bytes, path, scenario_hash);
}

}  // namespace amm
