// The stage cache of the runner (docs/DESIGN.md, "Runs, stages, figures"): the test
// episodes of one method on one layout in one replicate, its per-episode outcomes, behind
// a header line with the stage hash and a checksum of the body. A file that fails any
// check is reported and recomputed, never trusted. A method's outcomes depend on no other
// method (each draws from streams named by its own name), so adding a method to a
// finished run, or re-running a subset, reuses every other method's stage.
//
// Promise: a per-method stage (v4, `stages/<layout>__seed<S>__<method>.test.csv`) is read
// only under the hash of the scenario reduced to that layout, that method and the
// sections the method reads (or under the full hash earlier runs wrote); a stage of
// the earlier format (v3, one file per layout and seed holding every method of the run
// that wrote it) is read only under the hash of the scenario with the methods that file
// names, in its order, so an old run's stages are reused as they are or re-run, never
// misread.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "config/scenario.h"
#include "experiment/experiment.h"

namespace amm::runner_detail {

// The scenario reduced to what one layout's results depend on.
Scenario reduced(const Scenario& s, const LayoutDef& layout);
// `r` with the ICS keys `method` does not read at their defaults: the origin snap Td acts
// in ICS mode axis+origin only (perception/ics.h). What stage_hash() and model_hash() hash.
void drop_unread_ics(Scenario& r, const std::string& method);
// hashed_yaml(s) without the named top-level sections (each from its "name:" line to the next
// line that starts a top-level key): what a stage or model hash reads.
std::string yaml_without(const Scenario& s, std::initializer_list<const char*> sections);
// Hash of what one method's test stage depends on: everything but the output section
// (figures, baselines, the bootstrap and its windows only read finished stages) and the
// other methods; for a method without a model (random and the reference policies) also
// without the descriptor, vpr, rrf and nnql sections, and but for lookahead_oracle
// without the reference section, so a sweep over a learning setting tests those once;
// for a method whose ICS mode is not axis+origin with ics.origin_snap at its default (only
// that mode reads Td), so a sweep over Td tests those once.
std::uint64_t stage_hash(const Scenario& s, const LayoutDef& layout, const std::string& method);
// The hash every v4 stage was written under before stage_hash() dropped what a method
// does not read: everything but the output section and the other methods. A stage is
// read under either (the full hash implies the reduced one), so a stage written before
// is reused by the same scenario.
std::uint64_t full_stage_hash(const Scenario& s, const LayoutDef& layout, const std::string& method);
std::string stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed, const std::string& method);
// One method's stage (v4).
std::string encode_stage(std::uint64_t hash, const MethodRun& run);
// One test episode as a stage holds it, a line without its newline:
// METHOD,K,POLES,DETECTED...,LOCALIZED,POSITION_ERRORS,HEADING_ERRORS,OWN_ERRORS (every
// error the float's exact text, "-" for none). Episodes travel between ranks in this form
// too, so a stage file and a message have one codec.
std::string episode_line(const std::string& method, std::size_t k, const EpisodeOutcome& o);
// Reads an episode_line() of `method`'s episode k with steps + 1 steps into `o` (all but
// its wall seconds); `poles` >= 0 is the pole count it must report. Returns an empty
// string on success, else what was wrong.
std::string read_episode_line(std::string_view line, const std::string& method, std::size_t k, int steps, int poles,
                              EpisodeOutcome& o);
// The earlier format (v3): one stage per layout and seed over `s.methods`, hashed with
// all of them. Written only by tests (old runs made them); read by read_legacy_stage().
std::uint64_t legacy_stage_hash(const Scenario& s, const LayoutDef& layout);
std::string legacy_stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed);
std::string encode_legacy_stage(std::uint64_t hash, const std::vector<MethodRun>& runs);
// What a stage of the scenario can hold besides its shape (episodes, steps + 1 counts per
// episode, the methods in order): each test environment's pole count, and the model
// lines' bounds (a method without a model reports zeros).
struct StageExpectation {
  int episodes = 0, steps = 0;
  std::vector<int> poles;                    // per test environment; empty: not checked
  long max_train_steps = 0;                  // planned_train_steps()
  std::size_t max_model_bytes_per_item = 0;  // memory bytes per item at most (and 64 KiB per action memory)
  int actions = 0;
};
StageExpectation stage_expectation(const Scenario& s, const EnvironmentSet* envs);
// Fills run.episodes from a v4 stage text (run.method names the method it must hold);
// returns an empty string on success, else what was wrong.
std::string decode_stage(const std::string& text, std::uint64_t hash, const StageExpectation& e, MethodRun& run);
// read_stage(): decode_stage() of a stage of method `method` on `layout` in replicate
// scenario `s`, under stage_hash() and, failing that, full_stage_hash().
std::string read_stage(const std::string& text, const Scenario& s, const LayoutDef& layout, const std::string& method,
                       const StageExpectation& e, MethodRun& run);
// A v3 stage of replicate scenario `s` (its seed, layouts and every other value; its
// methods are ignored): the methods the file names are checked against the hash of `s`
// with those methods, then read. On success `runs` holds one run per method of the file
// (seed, layout and method set) and the result is empty; else it says what was wrong.
std::string read_legacy_stage(const std::string& text, const Scenario& s, const LayoutDef& layout,
                              const StageExpectation& e, std::vector<MethodRun>& runs);

}  // namespace amm::runner_detail
