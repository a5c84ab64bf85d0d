// The schema: every section's keys, types and ranges (docs/SCENARIOS.md documents every
// key). Each config struct has one field table (config/fields.h).
#pragma once

#include <string>
#include <vector>

#include "config/fields.h"
#include "config/scenario.h"

namespace amm::scenario_detail {

const Fields<LayoutDef>& layout_common_fields();  // besides `type`

struct LayoutTypeInfo {
  LayoutType type;
  const char* name;
  Fields<LayoutDef> fields;  // this type's own keys
};

const std::vector<LayoutTypeInfo>& layout_types();
const Fields<DomainShiftDef>& domain_shift_fields();
const Fields<RobotDef>& robot_fields();  // and the sections orf, odometry
const Fields<RangeFinderDef>& orf_fields();
const Fields<OdometryDef>& odometry_fields();
const Fields<EpisodeDef>& episode_fields();
const Fields<LocalMapDef>& local_map_fields();
const Fields<IcsDef>& ics_fields();
const Fields<DescriptorDef>& descriptor_fields();
const Fields<PlaceClassesDef>& vpr_fields();
const Fields<RrfDef>& rrf_fields();
const Fields<NnqlDef>& nnql_fields();
const Fields<LocalizationDef>& localization_fields();  // and the section ransac
const Fields<RansacDef>& ransac_fields();
const Fields<ReferenceDef>& reference_fields();
const Fields<OutputDef>& output_fields();

// The top-level keys.
extern const std::vector<std::string> kTopKeys;

// The layout type's own keys and name.
const LayoutTypeInfo& type_info(LayoutType t);

}  // namespace amm::scenario_detail
