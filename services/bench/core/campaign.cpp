#include "lunar/bench/campaign.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <tuple>

#include "lunar/common/errors.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/common/yaml_fields.hpp"
#include "lunar/guidance/config.hpp"
#include "lunar/guidance/flight_config.hpp"

namespace lunar::bench {
namespace {

using lunar::yaml::fmt_number;
using lunar::yaml::kInf;
using lunar::yaml::Section;

constexpr int kMaxRuns = kMaxCampaignRuns;

/// A name of a campaign or case: 1 to max_len letters, digits, '_', '.' or '-', starting with a
/// letter or digit (it names folders).
using lunar::yaml::valid_name;

/// SECTION.FIELD, optionally after "flight.": the section [a-z_]+, the field [A-Za-z0-9_]+.
bool valid_field_path(std::string path) {
  if (path.rfind("flight.", 0) == 0) {
    path = path.substr(7);
  }
  const std::size_t dot = path.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == path.size()) {
    return false;
  }
  const std::string section = path.substr(0, dot);
  const std::string field = path.substr(dot + 1);
  const auto lower = [](char ch) { return (ch >= 'a' && ch <= 'z') || ch == '_'; };
  // a field may carry a unit with capitals (max_thrust_N)
  const auto other = [](char ch) { return (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9'); };
  return std::all_of(section.begin(), section.end(), lower) &&
         std::all_of(field.begin(), field.end(), [&](char ch) { return lower(ch) || other(ch); });
}

/// The derived field of the paper's crossing angle: the start heading turned psi away from the
/// direction to the site (scenarios with a `start:` state).
constexpr const char* kPsiField = "psi_deg";
constexpr int kMaxValues = 1000;

/// SplitMix64: the runs' seeds and their draw streams from the master seed (portable: the same
/// campaign gives the same runs with any standard library).
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// A run's stream of uniform and normal draws (SplitMix64 in counter mode).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : state_(seed) {}
  /// Uniform in [0, 1).
  double uniform() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;
  }
  /// Standard normal (Box-Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

/// The node at a dotted path of a mapping (created when create), or an undefined node. (A
/// YAML::Node handle is moved with reset(): its operator= writes into the node it refers to.)
YAML::Node at_path(const YAML::Node& root, const std::string& path, bool create) {
  YAML::Node n(root);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!n.IsMap() && !(create && (n.IsNull() || !n.IsDefined()))) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    if (!create && !n[key]) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    YAML::Node child = n[key];
    if (dot == std::string::npos) {
      return child;
    }
    if (create && !child.IsMap()) {
      n[key] = YAML::Node(YAML::NodeType::Map);
    }
    const YAML::Node next = n[key];
    n.reset(next);
    start = dot + 1;
  }
}

std::optional<double> number_at(const YAML::Node& root, const std::string& path) {
  const YAML::Node n = at_path(YAML::Clone(root), path, false);
  if (!n || !n.IsScalar()) {
    return std::nullopt;
  }
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

/// Field paths a campaign may set: a scenario section and a field ("vehicle.isp_s"), or one of
/// the flight computer's configuration ("flight.vehicle.isp_s"); nothing that names the run.
void check_field_path(const Section& s, const std::string& key, const std::string& path) {
  if (path == kPsiField) {
    return;  // derived: checked against the base scenario by the caller
  }
  if (!valid_field_path(path)) {
    s.fail(s.field(key), path,
           "must be SECTION.FIELD of the scenario (e.g. vehicle.isp_s) or flight.SECTION.FIELD of the flight "
           "configuration");
  }
  if (path.rfind("flight.", 0) == 0) {
    // what the flight computer reports of its configuration (OUT/applied/guidance.json): a field it
    // does not report could never be checked as applied
    static const std::map<std::string, double> reported = guidance::flight_values(guidance::Config{});
    if (reported.count(path) == 0) {
      std::string list;
      for (const auto& [k, v] : reported) {
        list += (list.empty() ? "" : ", ") + k;
      }
      s.fail(s.field(key), path, "is not a flight configuration field a campaign may set (" + list + ")");
    }
    return;
  }
  const std::string section = path.substr(0, path.find('.'));
  static const char* kSections[] = {"moon", "vehicle", "orbit", "start", "site", "sensors", "handover", "crash"};
  if (std::find_if(std::begin(kSections), std::end(kSections), [&](const char* x) { return section == x; }) ==
      std::end(kSections)) {
    s.fail(s.field(key), path,
           "its section must be one of moon, vehicle, orbit, start, site, sensors, handover, crash (limits: the "
           "campaign's limits, faults: its faults, the seed: its seed)");
  }
}

/// The shortest text that reads back as v (15 to 17 significant digits: 0.1, not
/// 0.10000000000000001).
std::string number_text(double v) {
  std::string text;
  for (int digits = 15; digits <= 17; ++digits) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    text = os.str();
    if (std::strtod(text.c_str(), nullptr) == v) {
      break;
    }
  }
  return text;
}

struct Resolver {
  const Campaign& c;
  YAML::Node base;
  std::string flight_abs;

  /// The scenario of one run and its flight configuration overlay ("" when the base scenario's
  /// flight file is flown as it is), as YAML text; the scenario validated (ConfigError naming the
  /// run and its values).
  std::pair<std::string, std::string> resolve(const std::string& id, std::uint64_t seed,
                                              const std::vector<std::pair<std::string, double>>& params,
                                              const FaultCase* fault_case) const {
    YAML::Node root = YAML::Clone(base);
    root["name"] = c.name + "-" + id;
    root["seed"] = seed;
    // The flight configuration: the base scenario's, or an overlay of it in the run's folder when
    // the run changes it (flight.* fields; the site, which the flight computer is told too).
    YAML::Node flight(YAML::NodeType::Map);
    bool overlay = false;
    for (const auto& [field, value] : params) {
      if (field == kPsiField) {
        continue;  // below, once the start and the site are the run's
      }
      if (field.rfind("flight.", 0) == 0) {
        at_path(flight, field.substr(7), true) = value;
        overlay = true;
      } else {
        at_path(root, field, true) = value;
        if (field.rfind("site.", 0) == 0) {
          at_path(flight, field, true) = value;
          overlay = true;
        }
      }
    }
    for (const auto& [field, value] : params) {
      if (field == kPsiField) {
        // psi: the horizontal velocity's azimuth against the initial bearing to the site
        const auto deg = [&](const char* section, const char* key) { return root[section][key].as<double>(); };
        const double k = std::numbers::pi / 180.0;
        const double p1 = deg("start", "lat_deg") * k;
        const double p2 = deg("site", "lat_deg") * k;
        const double dl = (deg("site", "lon_deg") - deg("start", "lon_deg")) * k;
        const double bearing = std::atan2(std::sin(dl) * std::cos(p2),
                                          std::cos(p1) * std::sin(p2) - std::sin(p1) * std::cos(p2) * std::cos(dl));
        root["start"]["heading_deg"] = std::remainder(bearing / k - value, 360.0);
      }
    }
    std::string flight_text;
    if (overlay) {
      YAML::Node top(YAML::NodeType::Map);
      top["base"] = flight_abs;
      for (const auto& kv : flight) {
        top[kv.first] = kv.second;
      }
      YAML::Emitter fe;
      fe.SetDoublePrecision(17);
      fe << top;
      flight_text = "# The flight configuration of run " + id + " of campaign " + c.name +
                    ": the base scenario's, with what the run changes\n" + fe.c_str() + "\n";
      root["flight"] = "flight.yaml";
    } else if (!flight_abs.empty()) {
      root["flight"] = flight_abs;
    }
    for (const auto& [field, value] : c.limits) {
      at_path(root, "limits." + field, true) = value;
    }
    std::vector<std::string> added = c.faults_yaml;
    if (fault_case != nullptr) {
      added.insert(added.end(), fault_case->faults_yaml.begin(), fault_case->faults_yaml.end());
    }
    if (!added.empty()) {
      if (!root["faults"] || !root["faults"].IsSequence()) {
        root["faults"] = YAML::Node(YAML::NodeType::Sequence);
      }
      YAML::Node faults = root["faults"];
      for (const auto& f : added) {
        faults.push_back(YAML::Load(f));
      }
    }
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << root;
    std::string text = "# Run " + id + " of campaign " + c.name + " (" +
                       std::filesystem::weakly_canonical(c.file).string() + "), resolved by lunar-bench:\n";
    text += "# replay it alone with: lunar-bench run THIS_FILE\n";
    if (fault_case != nullptr) {
      text += "#   fault case " + fault_case->name + "\n";
    }
    for (const auto& [field, value] : params) {
      text += "#   " + field + " = " + number_text(value) + "\n";
    }
    text += out.c_str();
    text += "\n";
    try {
      (void)parse_scenario(text, c.file + ": run " + id);
    } catch (const ConfigError& e) {
      std::string vals;
      for (const auto& [field, value] : params) {
        vals += (vals.empty() ? "" : ", ") + field + " = " + fmt_number(value);
      }
      if (fault_case != nullptr) {
        vals += (vals.empty() ? "case " : ", case ") + fault_case->name;
      }
      throw ConfigError(std::string(e.what()) + (vals.empty() ? "" : " (the run's " + vals + ")"));
    }
    return {text, flight_text};
  }
};

Resolver make_resolver(const Campaign& c) {
  Resolver r{c, {}, {}};
  r.base = lunar::yaml::load_text(lunar::yaml::read_file(c.base_file, "base scenario file"), c.base_file);
  if (r.base["flight"] && r.base["flight"].IsScalar()) {
    std::filesystem::path f = r.base["flight"].Scalar();
    if (f.is_relative()) {
      f = std::filesystem::path(c.base_file).parent_path() / f;
    }
    r.flight_abs = std::filesystem::weakly_canonical(f).string();
  }
  return r;
}

/// The draw of one dispersion.
double draw(const Dispersion& d, Draws& g) {
  switch (d.kind) {
    case Dispersion::Kind::kUniform:
      return d.min + (d.max - d.min) * g.uniform();
    case Dispersion::Kind::kNormal:
      return d.mean + d.sigma * g.normal();
    case Dispersion::Kind::kTruncatedNormal:
      // Rejection: the file's check keeps at least 1/1000 of the distribution, so 100,000 tries
      // fail with a probability below 1e-43.
      for (int i = 0; i < 100'000; ++i) {
        const double v = d.mean + d.sigma * g.normal();
        if (v >= d.min && v <= d.max) {
          return v;
        }
      }
      return std::clamp(d.mean, d.min, d.max);
  }
  return d.mean;
}

std::string run_id(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d", i);
  return b;
}

}  // namespace

Campaign load_campaign(const std::string& path, std::vector<RunPlan>* plans) {
  const std::string text = lunar::yaml::read_file(path, "campaign file");
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  return parse_campaign(text, path, dir.string(), plans);
}

namespace {

Campaign parse_campaign_unguarded(const std::string& yaml_text, const std::string& file, const std::string& dir,
                                  std::vector<RunPlan>* plans, int max_runs) {
  Campaign c;
  c.file = file;
  c.dir = dir;
  YAML::Node root = lunar::yaml::load_text(yaml_text, file);
  Section top(root, file, "");
  c.name = top.text("name", "");
  if (!valid_name(c.name, 64)) {
    top.fail("name", c.name.empty() ? "<missing>" : c.name,
             "must be 1-64 letters, digits, '_', '.' or '-' (it names the campaign's folder and report), not "
             "starting with '.' or '-'");
  }
  const std::string base = top.text("base", "");
  if (base.empty()) {
    top.fail("base", "<missing>", "must name the base scenario file (relative to the campaign file)");
  }
  std::filesystem::path bp = base;
  if (bp.is_relative()) {
    bp = std::filesystem::path(dir) / bp;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(bp, ec)) {
    top.fail("base", base, "no such scenario file (" + bp.string() + ")");
  }
  c.base_file = std::filesystem::weakly_canonical(bp).string();
  c.seed = top.uinteger("seed", 1);
  c.samples = static_cast<int>(top.number("runs", 1, 1, kMaxRuns));
  if (static_cast<double>(c.samples) != top.number("runs", 1, 1, kMaxRuns)) {
    top.fail("runs", fmt_number(top.number("runs", 1, 1, kMaxRuns)), "must be a whole number");
  }
  c.run_timeout_s = top.number("timeout_s", 0.0, 0.0, 86400.0);

  // The base scenario itself must load: its errors are its own file's.
  (void)load_scenario(c.base_file);
  const Resolver probe_base = make_resolver(c);

  top.mark("sweep");
  if (YAML::Node list = root["sweep"]) {
    if (!list.IsSequence()) {
      top.fail("sweep", "<not a list>", "must be a list of {field, values}");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      Section s(list[i], file, "sweep[" + std::to_string(i) + "]");
      Sweep w;
      w.field = s.text("field", "");
      check_field_path(s, "field", w.field);
      if (w.field == kPsiField &&
          !(probe_base.base["start"] && probe_base.base["start"]["lat_deg"] && probe_base.base["start"]["lon_deg"] &&
            probe_base.base["site"] && probe_base.base["site"]["lat_deg"] && probe_base.base["site"]["lon_deg"])) {
        s.fail(s.field("field"), w.field,
               "the crossing angle turns the start heading: the base scenario needs start.lat_deg, start.lon_deg, "
               "site.lat_deg and site.lon_deg");
      }
      s.mark("values");
      const YAML::Node v = list[i]["values"];
      if (!v || !v.IsSequence() || v.size() == 0 || v.size() > static_cast<std::size_t>(kMaxValues)) {
        s.fail(s.field("values"), v && v.IsScalar() ? v.Scalar() : "...",
               "must be a list of 1 to " + std::to_string(kMaxValues) + " numbers");
      }
      for (std::size_t k = 0; k < v.size(); ++k) {
        double x = 0.0;
        try {
          x = v[k].as<double>();
        } catch (const YAML::Exception&) {
          s.fail(s.field("values[" + std::to_string(k) + "]"), v[k].IsScalar() ? v[k].Scalar() : "...",
                 "must be a number");
        }
        if (!std::isfinite(x)) {
          s.fail(s.field("values[" + std::to_string(k) + "]"), v[k].Scalar(), "must be a finite number");
        }
        w.values.push_back(x);
      }
      s.finish();
      for (const Sweep& other : c.sweeps) {
        if (other.field == w.field) {
          s.fail(s.field("field"), w.field, "is swept twice");
        }
      }
      c.sweeps.push_back(std::move(w));
    }
  }

  top.mark("dispersions");
  if (YAML::Node list = root["dispersions"]) {
    if (!list.IsSequence()) {
      top.fail("dispersions", "<not a list>", "must be a list of {field, dist, ...}");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      Section s(list[i], file, "dispersions[" + std::to_string(i) + "]");
      Dispersion d;
      d.field = s.text("field", "");
      check_field_path(s, "field", d.field);
      if (d.field == kPsiField) {
        s.fail(s.field("field"), d.field, "the crossing angle is swept, not dispersed (disperse start.heading_deg)");
      }
      const std::string dist = s.text("dist", "", {"uniform", "normal", "truncated_normal"});
      if (dist.empty()) {
        s.fail(s.field("dist"), "<missing>", "must be one of normal, truncated_normal, uniform");
      }
      d.kind = dist == "uniform"  ? Dispersion::Kind::kUniform
               : dist == "normal" ? Dispersion::Kind::kNormal
                                  : Dispersion::Kind::kTruncatedNormal;
      const std::optional<double> nominal = number_at(probe_base.base, d.field);
      if (d.kind == Dispersion::Kind::kUniform) {
        // min/max, or delta around the base scenario's value
        const std::optional<double> delta = s.optional_number("delta", 0.0, 1e12, true);
        if (delta) {
          if (!nominal) {
            s.fail(s.field("delta"), fmt_number(*delta),
                   "needs the base scenario's value of " + d.field + ", which it does not give: use min and max");
          }
          d.min = *nominal - *delta;
          d.max = *nominal + *delta;
        } else {
          d.min = s.number("min", 0.0, -1e12, 1e12);
          d.max = s.number("max", 0.0, -1e12, 1e12);
          if (!(d.max > d.min)) {
            s.fail(s.field("max"), fmt_number(d.max), "must be > min (" + fmt_number(d.min) + ")");
          }
        }
      } else {
        if (!nominal && !s.optional_number("mean", -1e12, 1e12)) {
          s.fail(s.field("mean"), "<missing>",
                 "needed: the base scenario gives no value of " + d.field + " to disperse around");
        }
        d.mean = s.number("mean", nominal.value_or(0.0), -1e12, 1e12);
        if (!s.optional_number("sigma", 0.0, 1e12, true)) {
          s.fail(s.field("sigma"), "<missing>", "must be given (> 0)");
        }
        d.sigma = s.number("sigma", 0.0, 0.0, 1e12, true);
        if (d.kind == Dispersion::Kind::kTruncatedNormal) {
          d.min = s.number("min", d.mean - 3.0 * d.sigma, -1e12, 1e12);
          d.max = s.number("max", d.mean + 3.0 * d.sigma, -1e12, 1e12);
          if (!(d.max > d.min)) {
            s.fail(s.field("max"), fmt_number(d.max), "must be > min (" + fmt_number(d.min) + ")");
          }
          const double kept = normal_cdf((d.max - d.mean) / d.sigma) - normal_cdf((d.min - d.mean) / d.sigma);
          if (!(kept >= 1e-3)) {
            s.fail(s.field("min"), fmt_number(d.min) + ".." + fmt_number(d.max),
                   "keeps " + fmt_number(kept) + " of the distribution: must keep at least 0.001");
          }
        }
      }
      s.finish();
      for (const Dispersion& other : c.dispersions) {
        if (other.field == d.field) {
          s.fail(s.field("field"), d.field, "is dispersed twice");
        }
      }
      for (const Sweep& w : c.sweeps) {
        if (w.field == d.field) {
          s.fail(s.field("field"), d.field, "is also swept");
        }
      }
      c.dispersions.push_back(d);
    }
  }

  top.mark("faults");
  if (YAML::Node list = root["faults"]) {
    if (!list.IsSequence()) {
      top.fail("faults", "<not a list>", "must be a list of scenario faults ({type, t_s, ...})");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].IsMap()) {
        top.fail("faults[" + std::to_string(i) + "]", "...", "must be a mapping (a scenario fault)");
      }
      YAML::Emitter e;
      e << YAML::Flow << list[i];
      c.faults_yaml.push_back(e.c_str());
    }
  }

  top.mark("cases");
  if (YAML::Node list = root["cases"]) {
    if (!list.IsSequence() || list.size() == 0) {
      top.fail("cases", "...", "must be a non-empty list of {name, faults}");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      Section s(list[i], file, "cases[" + std::to_string(i) + "]");
      FaultCase fc;
      fc.name = s.text("name", "");
      if (!valid_name(fc.name, 32)) {
        s.fail(s.field("name"), fc.name.empty() ? "<missing>" : fc.name,
               "must be 1-32 letters, digits, '_', '.' or '-'");
      }
      for (const FaultCase& other : c.cases) {
        if (other.name == fc.name) {
          s.fail(s.field("name"), fc.name, "names two cases");
        }
      }
      s.mark("faults");
      if (const YAML::Node faults = list[i]["faults"]) {
        if (!faults.IsSequence()) {
          s.fail(s.field("faults"), "...", "must be a list of scenario faults ({type, t_s, ...})");
        }
        for (std::size_t k = 0; k < faults.size(); ++k) {
          if (!faults[k].IsMap()) {
            s.fail(s.field("faults[" + std::to_string(k) + "]"), "...", "must be a mapping (a scenario fault)");
          }
          YAML::Emitter e;
          e << YAML::Flow << faults[k];
          fc.faults_yaml.push_back(e.c_str());
        }
      }
      s.finish();
      c.cases.push_back(std::move(fc));
    }
  }

  {
    Section s = top.sub("limits");
    for (const char* key : {"vertical_speed_mps", "horizontal_speed_mps", "tilt_deg", "miss_distance_m"}) {
      if (const std::optional<double> v = s.optional_number(key, 0.0, 1e9, true)) {
        c.limits[key] = *v;
      }
    }
    s.finish();
  }
  {
    Section s = top.sub("pass");
    c.pass.propellant_margin_kg = s.optional_number("propellant_margin_kg", 0.0, 1e9);
    c.pass.no_safe_mode = s.boolean("no_safe_mode", false);
    c.pass.zero_recording_gaps = s.boolean("zero_recording_gaps", true);
    s.finish();
  }
  top.finish();

  double total = c.samples * static_cast<double>(std::max<std::size_t>(1, c.cases.size()));
  for (const Sweep& w : c.sweeps) {
    total *= static_cast<double>(w.values.size());
  }
  if (total > std::min(max_runs, kMaxRuns)) {
    top.fail("runs", fmt_number(total) + " runs in all", "at most " + std::to_string(std::min(max_runs, kMaxRuns)));
  }
  // Every run's scenario must load: a sweep value or a draw out of a field's bounds is the
  // campaign's error, found before the first run starts.
  std::vector<RunPlan> planned = plan_runs(c);
  if (plans != nullptr) {
    *plans = std::move(planned);
  }
  return c;
}

}  // namespace

Campaign parse_campaign(const std::string& yaml_text, const std::string& file, const std::string& dir,
                        std::vector<RunPlan>* plans, int max_runs) {
  return lunar::yaml::guarded(file, [&] { return parse_campaign_unguarded(yaml_text, file, dir, plans, max_runs); });
}

std::vector<RunPlan> plan_runs(const Campaign& c) {
  const Resolver r = make_resolver(c);
  std::size_t points = 1;
  for (const Sweep& w : c.sweeps) {
    points *= w.values.size();
  }
  const std::size_t ncases = std::max<std::size_t>(1, c.cases.size());
  std::vector<RunPlan> runs;
  runs.reserve(ncases * points * static_cast<std::size_t>(c.samples));
  int index = 0;
  for (std::size_t cp = 0; cp < ncases * points; ++cp) {
    const FaultCase* fault_case = c.cases.empty() ? nullptr : &c.cases[cp / points];
    const std::size_t p = cp % points;
    // the sweep point: the first sweep outermost
    std::vector<std::pair<std::string, double>> point;
    std::size_t rest = p;
    std::size_t stride = points;
    for (const Sweep& w : c.sweeps) {
      stride /= w.values.size();
      point.emplace_back(w.field, w.values[rest / stride]);
      rest %= stride;
    }
    for (int k = 0; k < c.samples; ++k, ++index) {
      RunPlan plan;
      plan.index = index;
      plan.id = run_id(index);
      const std::uint64_t stream = splitmix64(c.seed ^ splitmix64(static_cast<std::uint64_t>(index) + 1));
      plan.seed = (splitmix64(stream) >> 2) | 1;  // a positive 62-bit seed
      plan.params = point;
      plan.case_name = fault_case != nullptr ? fault_case->name : "";
      Draws g(stream);
      for (const Dispersion& d : c.dispersions) {
        plan.params.emplace_back(d.field, draw(d, g));
      }
      std::tie(plan.scenario_yaml, plan.flight_yaml) = r.resolve(plan.id, plan.seed, plan.params, fault_case);
      runs.push_back(std::move(plan));
    }
  }
  return runs;
}

RunResult judge_run(const Campaign& c, const RunPlan& plan, int exit_code, const nlohmann::json& summary,
                    const nlohmann::json& digest, const std::string& error_hint, double wall_time_s) {
  RunResult r;
  r.index = plan.index;
  r.id = plan.id;
  r.params = plan.params;
  r.case_name = plan.case_name;
  r.seed = plan.seed;
  r.wall_time_s = wall_time_s;
  r.touchdown = nullptr;
  r.applied = nullptr;
  r.end = nullptr;
  r.limits = nlohmann::json::array();
  const auto fail_error = [&](std::string why) {
    r.status = "error";
    r.error = std::move(why);
    return r;
  };
  if (summary.is_object()) {
    r.verdict = summary.value("verdict", "");
    r.touchdown = summary.contains("touchdown") ? summary["touchdown"] : nlohmann::json(nullptr);
    r.gaps = summary.value("gaps", std::uint64_t{0});
    r.end = summary.contains("end") ? summary["end"] : nlohmann::json(nullptr);
    r.limits = summary.contains("limits") ? summary["limits"] : nlohmann::json::array();
  }
  // safe-mode entries: the monitor's digest (multi-process), or the in-process bench's summary;
  // unknown after a restart of the monitor (each segment's monitor counts only what it saw)
  const std::size_t segments =
      summary.is_object() && summary.contains("recording_segments") && summary["recording_segments"].is_array()
          ? summary["recording_segments"].size()
          : 0;
  bool safe_mode_known = false;
  if (segments > 1) {
    // neither the digest nor the summary has them
  } else if (digest.is_object() && digest.contains("guidance")) {
    r.safe_mode_entries = digest["guidance"].value("safe_mode_entries", std::uint64_t{0});
    safe_mode_known = true;
  } else if (summary.is_object() && summary.contains("safe_mode_entries") && summary["safe_mode_entries"].is_number()) {
    r.safe_mode_entries = summary["safe_mode_entries"].get<std::uint64_t>();
    safe_mode_known = true;
  }
  if (!error_hint.empty()) {
    return fail_error(error_hint);
  }
  if (!summary.is_object()) {
    return fail_error("the bench wrote no run summary (exit code " + std::to_string(exit_code) + ")");
  }
  const std::string message = summary.value("message", "");
  if (exit_code == kExitBadInput) {
    return fail_error("the bench refused the run's input: " + message);
  }
  if (exit_code == kExitServiceFailed) {
    return fail_error("the run failed: " + (message.empty() ? std::string("a service failed") : message));
  }
  if (exit_code != kExitOk && exit_code != kExitLimitFailed) {
    return fail_error("the bench exited with code " + std::to_string(exit_code));
  }
  const Scenario sc = parse_scenario(plan.scenario_yaml, plan.id);
  if (r.verdict != sc.expect_verdict) {
    r.failures.push_back("verdict " + r.verdict + ": expected " + sc.expect_verdict +
                         (message.empty() ? "" : " (" + message + ")"));
  }
  if (summary.contains("limits") && summary["limits"].is_array()) {
    for (const auto& l : summary["limits"]) {
      if (!l.value("pass", true)) {
        const std::string v = l["value"].is_number() ? fmt_number(l["value"].get<double>()) : "none";
        r.failures.push_back(l.value("name", "?") + " = " + v + ": limit " +
                             fmt_number(l.value("limit", std::numeric_limits<double>::quiet_NaN())));
      }
    }
  }
  if (c.pass.propellant_margin_kg) {
    if (!r.touchdown.is_object()) {
      if (sc.expect_verdict == "landed") {
        r.failures.push_back("propellant_left_kg: no touchdown to measure it at (margin " +
                             fmt_number(*c.pass.propellant_margin_kg) + " kg)");
      }
    } else {
      const double left = r.touchdown.value("propellant_left_kg", 0.0);
      if (left < *c.pass.propellant_margin_kg) {
        r.failures.push_back("propellant_left_kg = " + fmt_number(left) + ": margin " +
                             fmt_number(*c.pass.propellant_margin_kg));
      }
    }
  }
  if (c.pass.zero_recording_gaps && r.gaps > 0) {
    r.failures.push_back("recording gaps = " + std::to_string(r.gaps) + ": must be 0");
  }
  if (c.pass.zero_recording_gaps && segments > 1) {
    r.failures.push_back("recording segments = " + std::to_string(segments) +
                         ": must be 1 (the monitor was restarted: what was written between its segments is lost)");
  }
  if (c.pass.no_safe_mode) {
    if (!safe_mode_known) {
      r.failures.push_back(
          std::string("safe_mode_entries: ") +
          (segments > 1 ? "unknown: the monitor was restarted, and each of its segments saw only part of the flight"
                        : "neither the monitor's digest.json nor the run summary says") +
          " (no_safe_mode asked)");
    } else if (r.safe_mode_entries > 0) {
      r.failures.push_back("safe_mode_entries = " + std::to_string(r.safe_mode_entries) + ": must be 0");
    }
  }
  if (exit_code == kExitLimitFailed && r.failures.empty()) {
    r.failures.push_back("the bench exited 1 (a limit failed): " + message);
  }
  r.status = r.failures.empty() ? "pass" : "fail";
  return r;
}

std::string applying_service(const std::string& field) {
  if (field.rfind("flight.", 0) == 0) {
    return "guidance";
  }
  if (field.rfind("sensors.", 0) == 0) {
    return "imu";
  }
  for (const char* p : {"vehicle.", "start.", "orbit.", "moon."}) {
    if (field.rfind(p, 0) == 0) {
      return "plant";
    }
  }
  return "";
}

void check_applied(const RunPlan& plan, const nlohmann::json& applied, RunResult& r) {
  r.applied = applied;
  for (const auto& [field, value] : plan.params) {
    const std::string service = applying_service(field);
    if (service.empty()) {
      continue;
    }
    const nlohmann::json* values = nullptr;
    if (applied.is_object() && applied.contains(service) && applied[service].is_object()) {
      values = &applied[service];
    }
    if (values == nullptr || !values->contains(field) || !(*values)[field].is_number()) {
      std::string why = field;
      why += " = " + fmt_number(value) + " not applied: " + service + " does not report it";
      if (values == nullptr) {
        why += " (no out/applied/" + service + ".json)";
      }
      r.failures.push_back(why);
      continue;
    }
    const double got = (*values)[field].get<double>();
    // the value drawn, written with 17 digits and read back: equal within rounding; a value the
    // service derives back from its state (an altitude |r| - R of the Moon's 1.7e6 m) within 1 um
    if (std::fabs(got - value) > 1e-12 * std::max(1.0, std::fabs(value)) + 1e-6) {
      std::string why = field;
      why += " = " + number_text(value) + " not applied: " + service + " applied " + number_text(got);
      r.failures.push_back(why);
    }
  }
  if (r.status == "pass" && !r.failures.empty()) {
    r.status = "fail";
  }
}

nlohmann::json result_to_json(const RunResult& r) {
  nlohmann::json params = nlohmann::json::array();
  for (const auto& [f, v] : r.params) {
    params.push_back({{"field", f}, {"value", v}});
  }
  return {{"index", r.index},
          {"id", r.id},
          {"status", r.status},
          {"failures", r.failures},
          {"error", r.error},
          {"verdict", r.verdict},
          {"wall_time_s", r.wall_time_s},
          {"touchdown", r.touchdown},
          {"end", r.end},
          {"limits", r.limits},
          {"applied", r.applied},
          {"params", params},
          {"seed", r.seed},
          {"case", r.case_name},
          {"gaps", r.gaps},
          {"safe_mode_entries", r.safe_mode_entries}};
}

RunResult result_from_json(const nlohmann::json& j) {
  RunResult r;
  r.index = j.at("index").get<int>();
  r.id = j.at("id").get<std::string>();
  r.status = j.at("status").get<std::string>();
  r.failures = j.value("failures", std::vector<std::string>{});
  r.error = j.value("error", "");
  r.verdict = j.value("verdict", "");
  r.wall_time_s = j.value("wall_time_s", 0.0);
  r.touchdown = j.contains("touchdown") ? j["touchdown"] : nlohmann::json(nullptr);
  r.end = j.contains("end") ? j["end"] : nlohmann::json(nullptr);
  r.limits = j.contains("limits") ? j["limits"] : nlohmann::json::array();
  r.applied = j.contains("applied") ? j["applied"] : nlohmann::json(nullptr);
  for (const auto& p : j.value("params", nlohmann::json::array())) {
    r.params.emplace_back(p.at("field").get<std::string>(), p.at("value").get<double>());
  }
  r.seed = j.value("seed", std::uint64_t{0});
  r.case_name = j.value("case", "");
  r.gaps = j.value("gaps", std::uint64_t{0});
  r.safe_mode_entries = j.value("safe_mode_entries", std::uint64_t{0});
  return r;
}

CampaignTally tally(const std::vector<RunResult>& results) {
  CampaignTally t;
  for (const RunResult& r : results) {
    (r.status == "pass" ? t.pass : r.status == "fail" ? t.fail : t.error)++;
  }
  return t;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (const char ch : s) {
    switch (ch) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        // XML 1.0 allows no control characters but tab, newline and carriage return
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') {
          o += "?";
        } else {
          o += ch;
        }
    }
  }
  return o;
}

namespace {

std::string params_text(const RunResult& r) {
  std::string t = r.case_name.empty() ? "" : "case " + r.case_name;
  for (const auto& [f, v] : r.params) {
    t += (t.empty() ? "" : ", ") + f + " = " + fmt_number(v);
  }
  return t;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    return s;
  }
  std::string o = "\"";
  for (const char ch : s) {
    o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  }
  return o + "\"";
}

std::string td_number(const RunResult& r, const char* key) {
  if (!r.touchdown.is_object() || !r.touchdown.contains(key) || !r.touchdown[key].is_number()) {
    return "";
  }
  return number_text(r.touchdown[key].get<double>());
}

std::string reason(const RunResult& r) {
  if (r.status == "error") {
    return r.error;
  }
  std::string t;
  for (const auto& f : r.failures) {
    t += (t.empty() ? "" : "; ") + f;
  }
  return t;
}

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s);
  return b;
}

}  // namespace

namespace {

/// Worse first: an error, then a failure, then the harder touchdown (vertical speed).
bool worse(const RunResult& a, const RunResult& b) {
  const auto rank = [](const RunResult& r) { return r.status == "error" ? 0 : r.status == "fail" ? 1 : 2; };
  if (rank(a) != rank(b)) {
    return rank(a) < rank(b);
  }
  const double va = a.touchdown.is_object() ? a.touchdown.value("vertical_speed_mps", 0.0) : 0.0;
  const double vb = b.touchdown.is_object() ? b.touchdown.value("vertical_speed_mps", 0.0) : 0.0;
  return va > vb;
}

}  // namespace

std::vector<std::size_t> refly_sample(const std::vector<RunResult>& results, int k, std::uint64_t seed) {
  std::vector<std::size_t> out;
  if (results.empty() || k <= 0) {
    return out;
  }
  std::size_t worst = 0;
  for (std::size_t i = 1; i < results.size(); ++i) {
    if (worse(results[i], results[worst])) {
      worst = i;
    }
  }
  out.push_back(worst);
  std::vector<std::size_t> rest;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (i != worst) {
      rest.push_back(i);
    }
  }
  Draws g(splitmix64(seed ^ 0x7265666C79ULL));  // "refly"
  while (static_cast<int>(out.size()) < k && !rest.empty()) {
    const auto j = static_cast<std::size_t>(g.uniform() * static_cast<double>(rest.size()));
    out.push_back(rest[std::min(j, rest.size() - 1)]);
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(std::min(j, rest.size() - 1)));
  }
  return out;
}

RunResult judge_refly(const RunResult& inprocess, const nlohmann::json& inprocess_summary, int exit_code,
                      const nlohmann::json& multiprocess_summary, double wall_time_s) {
  RunResult r;
  r.index = inprocess.index;
  r.id = inprocess.id;
  r.params = inprocess.params;
  r.case_name = inprocess.case_name;
  r.seed = inprocess.seed;
  r.wall_time_s = wall_time_s;
  r.touchdown = nullptr;
  if (!multiprocess_summary.is_object()) {
    r.status = "error";
    r.error = "the multi-process bench wrote no run summary (exit code " + std::to_string(exit_code) + ")";
    return r;
  }
  r.verdict = multiprocess_summary.value("verdict", "");
  r.touchdown = multiprocess_summary.contains("touchdown") ? multiprocess_summary["touchdown"] : nlohmann::json();
  if (exit_code != kExitOk && exit_code != kExitLimitFailed) {
    r.status = "error";
    r.error = "the multi-process bench exited " + std::to_string(exit_code) + ": " +
              multiprocess_summary.value("message", "");
    return r;
  }
  const nlohmann::json in = inprocess_summary.is_object() ? inprocess_summary : nlohmann::json::object();
  for (const char* key : {"verdict", "touchdown", "end"}) {
    const nlohmann::json a = in.contains(key) ? in[key] : nlohmann::json();
    const nlohmann::json b = multiprocess_summary.contains(key) ? multiprocess_summary[key] : nlohmann::json();
    if (a != b) {
      r.failures.push_back(std::string(key) + " differs: in-process " + a.dump() + ", multi-process " + b.dump());
    }
  }
  r.status = r.failures.empty() ? "pass" : "fail";
  return r;
}

namespace {

void write_suite(std::ostringstream& x, const std::string& suite, const std::string& classname,
                 const std::vector<RunResult>& results, double wall_time_s, const Campaign& c, bool properties) {
  const CampaignTally t = tally(results);
  x << "  <testsuite name=\"" << xml_escape(suite) << "\" tests=\"" << results.size() << "\" failures=\"" << t.fail
    << "\" errors=\"" << t.error << "\" skipped=\"0\" time=\"" << seconds_text(wall_time_s) << "\">\n";
  if (properties) {
    x << "    <properties>\n";
    x << "      <property name=\"campaign_file\" value=\"" << xml_escape(c.file) << "\"/>\n";
    x << "      <property name=\"base_scenario\" value=\"" << xml_escape(c.base_file) << "\"/>\n";
    x << "      <property name=\"seed\" value=\"" << c.seed << "\"/>\n";
    x << "    </properties>\n";
  }
  for (const RunResult& r : results) {
    const std::string p = params_text(r);
    x << "    <testcase classname=\"" << xml_escape(classname) << "\" name=\"run " << r.id
      << (p.empty() ? "" : " (" + xml_escape(p) + ")") << "\" time=\"" << seconds_text(r.wall_time_s) << "\">\n";
    if (r.status == "fail") {
      std::string all;
      for (const auto& f : r.failures) {
        all += f + "\n";
      }
      x << "      <failure message=\"" << xml_escape(r.failures.empty() ? "failed" : r.failures.front())
        << "\" type=\"criterion\">" << xml_escape(all) << "</failure>\n";
    } else if (r.status == "error") {
      x << "      <error message=\"" << xml_escape(r.error) << "\" type=\"run\">" << xml_escape(r.error)
        << "</error>\n";
    }
    x << "      <system-out>"
      << xml_escape("runs/" + r.id + ": verdict " + (r.verdict.empty() ? "none" : r.verdict) + ", seed " +
                    std::to_string(r.seed))
      << "</system-out>\n";
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n";
}

}  // namespace

std::string junit_xml(const Campaign& c, const std::vector<RunResult>& results, double wall_time_s,
                      const std::vector<RunResult>& refly) {
  const CampaignTally t = tally(results);
  const CampaignTally tr = tally(refly);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"lunar-bench campaign " << xml_escape(c.name) << "\" tests=\""
    << results.size() + refly.size() << "\" failures=\"" << t.fail + tr.fail << "\" errors=\"" << t.error + tr.error
    << "\" time=\"" << seconds_text(wall_time_s) << "\">\n";
  write_suite(x, c.name, "campaign." + c.name, results, wall_time_s, c, true);
  if (!refly.empty()) {
    double s = 0.0;
    for (const RunResult& r : refly) {
      s += r.wall_time_s;
    }
    write_suite(x, c.name + ".multiprocess", "campaign." + c.name + ".multiprocess", refly, s, c, false);
  }
  x << "</testsuites>\n";
  return x.str();
}

std::string runs_csv(const Campaign& c, const std::vector<RunResult>& results) {
  std::ostringstream o;
  std::vector<std::string> fields;
  for (const Sweep& w : c.sweeps) {
    fields.push_back(w.field);
  }
  for (const Dispersion& d : c.dispersions) {
    fields.push_back(d.field);
  }
  static const char* kTd[] = {"vertical_speed_mps", "horizontal_speed_mps", "tilt_deg",           "miss_distance_m",
                              "downrange_error_m",  "crossrange_error_m",   "propellant_left_kg", "time_s"};
  o << "run,seed" << (c.cases.empty() ? "" : ",case");
  for (const auto& f : fields) {
    o << "," << csv_field(f);
  }
  o << ",status,verdict";
  for (const char* k : kTd) {
    o << ",touchdown." << k;
  }
  // every limit any run reports, by name, and how each run ended
  std::vector<std::string> limit_names;
  for (const RunResult& r : results) {
    for (const auto& l : r.limits.is_array() ? r.limits : nlohmann::json::array()) {
      const std::string n = l.value("name", "");
      if (!n.empty() && std::find(limit_names.begin(), limit_names.end(), n) == limit_names.end()) {
        limit_names.push_back(n);
      }
    }
  }
  for (const auto& n : limit_names) {
    o << ",limit." << csv_field(n);
  }
  static const char* kEnd[] = {"reason", "time_s", "altitude_m", "vertical_speed_mps", "miss_distance_m"};
  for (const char* k : kEnd) {
    o << ",end." << k;
  }
  o << ",gaps,safe_mode_entries,wall_time_s,reason\n";
  for (const RunResult& r : results) {
    o << r.id << "," << r.seed;
    if (!c.cases.empty()) {
      o << "," << csv_field(r.case_name);
    }
    for (const auto& f : fields) {
      const auto it = std::find_if(r.params.begin(), r.params.end(), [&](const auto& p) { return p.first == f; });
      o << "," << (it == r.params.end() ? "" : number_text(it->second));
    }
    o << "," << r.status << "," << r.verdict;
    for (const char* k : kTd) {
      o << "," << td_number(r, k);
    }
    for (const auto& n : limit_names) {
      std::string v;
      for (const auto& l : r.limits.is_array() ? r.limits : nlohmann::json::array()) {
        if (l.value("name", "") == n && l.contains("value") && l["value"].is_number()) {
          v = number_text(l["value"].get<double>());
        }
      }
      o << "," << v;
    }
    for (const char* k : kEnd) {
      std::string v;
      if (r.end.is_object() && r.end.contains(k)) {
        v = r.end[k].is_number() ? number_text(r.end[k].get<double>())
                                 : (r.end[k].is_string() ? r.end[k].get<std::string>() : "");
      }
      o << "," << csv_field(v);
    }
    o << "," << r.gaps << "," << r.safe_mode_entries << "," << seconds_text(r.wall_time_s) << ","
      << csv_field(reason(r)) << "\n";
  }
  return o.str();
}

std::string report_html(const Campaign& c, const std::vector<RunResult>& results,
                        const std::vector<std::pair<std::string, std::string>>& plots_svg, double wall_time_s) {
  const CampaignTally t = tally(results);
  // The worst first: errors, then failures, then the passes by their touchdown's vertical speed.
  std::vector<const RunResult*> order;
  order.reserve(results.size());
  for (const RunResult& r : results) {
    order.push_back(&r);
  }
  const auto rank = [](const RunResult* r) { return r->status == "error" ? 0 : r->status == "fail" ? 1 : 2; };
  std::stable_sort(order.begin(), order.end(), [&](const RunResult* a, const RunResult* b) {
    if (rank(a) != rank(b)) {
      return rank(a) < rank(b);
    }
    const double va = a->touchdown.is_object() ? a->touchdown.value("vertical_speed_mps", 0.0) : 0.0;
    const double vb = b->touchdown.is_object() ? b->touchdown.value("vertical_speed_mps", 0.0) : 0.0;
    return va > vb;
  });
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>campaign " << xml_escape(c.name)
    << "</title>\n<style>\nbody{font:14px system-ui,sans-serif;margin:1.5em;color:#1d2330}\n"
       "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccd;padding:2px 8px;"
       "text-align:right}th{background:#eef}td.l,th.l{text-align:left}\n.pass{color:#176d2a}.fail{color:#a33}"
       ".error{color:#8a4b00;font-weight:bold}\n.plots{display:flex;flex-wrap:wrap;gap:1em}.plots figure{margin:0}"
       "figcaption{font-weight:bold}\n</style></head><body>\n";
  h << "<h1>campaign " << xml_escape(c.name) << "</h1>\n";
  h << "<p>" << results.size() << " runs: <span class=\"pass\">" << t.pass << " passed</span>, <span class=\"fail\">"
    << t.fail << " failed</span>, <span class=\"error\">" << t.error << " errors</span>, in "
    << seconds_text(wall_time_s) << " s. Base scenario <code>" << xml_escape(c.base_file) << "</code>, master seed "
    << c.seed << ", campaign file <code>" << xml_escape(c.file) << "</code>. Reports: <a href=\"junit.xml\">junit.xml"
    << "</a>, <a href=\"runs.csv\">runs.csv</a>.</p>\n";
  h << "<h2>pass criteria</h2><ul><li>the scenario's verdict and touchdown limits";
  for (const auto& [k, v] : c.limits) {
    h << ", " << xml_escape(k) << " &le; " << xml_escape(fmt_number(v));
  }
  h << "</li>";
  if (c.pass.propellant_margin_kg) {
    h << "<li>propellant left &ge; " << xml_escape(fmt_number(*c.pass.propellant_margin_kg)) << " kg</li>";
  }
  if (c.pass.no_safe_mode) {
    h << "<li>no safe-mode entry</li>";
  }
  if (c.pass.zero_recording_gaps) {
    h << "<li>no recording gap</li>";
  }
  h << "</ul>\n<h2>plots</h2>\n<div class=\"plots\">\n";
  for (const auto& [name, svg] : plots_svg) {
    h << "<figure><figcaption>" << xml_escape(name) << "</figcaption>\n" << svg << "\n</figure>\n";
  }
  h << "</div>\n<h2>runs, the worst first</h2>\n<table><tr><th>run</th><th class=\"l\">status</th>"
       "<th class=\"l\">verdict</th><th>vertical [m/s]</th><th>horizontal [m/s]</th><th>tilt [deg]</th>"
       "<th>miss [m]</th><th>propellant left [kg]</th><th class=\"l\">parameters</th><th class=\"l\">why</th>"
       "<th class=\"l\">files</th></tr>\n";
  for (const RunResult* r : order) {
    const auto td = [&](const char* k) {
      const std::string v = td_number(*r, k);
      return v.empty() ? std::string("&ndash;") : xml_escape(fmt_number(std::stod(v)));
    };
    const std::string dir = "runs/" + r->id + "/";
    h << "<tr><td><a href=\"" << dir << "scenario.yaml\">" << r->id << "</a></td><td class=\"l " << r->status << "\">"
      << r->status << "</td><td class=\"l\">" << xml_escape(r->verdict) << "</td><td>" << td("vertical_speed_mps")
      << "</td><td>" << td("horizontal_speed_mps") << "</td><td>" << td("tilt_deg") << "</td><td>"
      << td("miss_distance_m") << "</td><td>" << td("propellant_left_kg") << "</td><td class=\"l\">"
      << xml_escape(params_text(*r)) << "</td><td class=\"l\">" << xml_escape(reason(*r))
      << "</td><td class=\"l\"><a href=\"" << dir << "out/recording.mcap\">recording</a> <a href=\"" << dir
      << "bench.log\">log</a></td></tr>\n";
  }
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace lunar::bench
