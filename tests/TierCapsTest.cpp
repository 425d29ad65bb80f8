// The calibration run on the real device (lavapipe here) and `lantern caps` as a user
// runs it: chosen tier with its measured cost, the cache used on the second run, and
// --tier refused with the reason when the tier is not possible.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "GpuTestUtil.h"
#include "session/TierCalibration.h"

using namespace lantern;

namespace {

std::filesystem::path freshDir(const char* name) {
    const auto dir = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir);
    return dir;
}

nlohmann::json capsJson(const std::string& flags) {
    const auto r = test::runProgram(test::lanternProgram() + " caps --json " + flags);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return nlohmann::json::parse(r.output.substr(r.output.find('{')));
}

}  // namespace

TEST_CASE("tier calibration: medians per possible tier, cached, remeasured when asked") {
    auto session =
        session::RenderSession::create(test::sessionDesc(test::defaultScene(), 2, 320, 180));
    REQUIRE(session);
    session::TierCalibrationDesc desc;
    desc.cache_dir = freshDir("lantern-tier-calibration-test");
    desc.progress = false;
    desc.warmup = 2;
    desc.frames = 5;
    auto first = session::calibrateTiers(**session, desc);
    REQUIRE(first);
    CHECK(first->source == "measured");
    CHECK(first->cache_reason.find("no cache file") == 0);
    const auto caps = session::tierCapabilities((*session)->device().info());
    // Possible on the device and drawable by this renderer (rt-shadows and the ReSTIR tiers
    // need a device made with ray tracing, which this session's is not).
    size_t possible = 0;
    const render::Renderer& renderer = (*session)->renderer();
    for (const auto& p : tier::possibleTiers(caps))
        possible += p.possible &&
                            (p.tier != tier::Tier::RtShadows || renderer.rtShadowsAvailable()) &&
                            (p.tier != tier::Tier::RestirDi || renderer.restirAvailable()) &&
                            (p.tier != tier::Tier::RestirGi || renderer.restirGiAvailable())
                        ? 1
                        : 0;
    REQUIRE(possible >= 1);
    REQUIRE(first->calibration.samples.size() == 2 * possible);  // two shapes per tier
    for (const auto& s : first->calibration.samples) {
        CHECK(s.median_ms > 0.0);
        CHECK(s.width <= 320);  // within the renderer's largest size
    }
    CHECK(std::filesystem::exists(first->cache_file));
    auto second = session::calibrateTiers(**session, desc);
    REQUIRE(second);
    CHECK(second->source == "cache");
    CHECK(second->calibration.samples.size() == first->calibration.samples.size());
    CHECK(second->calibration.samples[0].median_ms == first->calibration.samples[0].median_ms);
    desc.use_cache = false;
    auto again = session::calibrateTiers(**session, desc);
    REQUIRE(again);
    CHECK(again->source == "measured");
    CHECK((*session)->device().validationErrorCount() == 0);
    std::filesystem::remove_all(desc.cache_dir);
}

TEST_CASE("lantern caps: chosen tier with measured costs, the cache on the second run") {
    const auto dir = freshDir("lantern-caps-cache-test");
    const std::string flags = "--cache-dir " + dir.string();
    const auto first = capsJson(flags);
    CHECK(first["schema"] == "lantern.caps/2");
    // The host score measured the calibration (and cached it); the tier decision read it.
    CHECK(first["host_score"]["source"] == "calibration");
    CHECK(first["host_score"]["from"] == "tier calibration");
    CHECK(first["host_score"]["reason"].get<std::string>().find("tier calibration: raster") == 0);
    CHECK(first["host_score"]["score"].get<uint32_t>() > 0);
    CHECK(first["calibration"]["source"] == "cache");
    REQUIRE(first["tier_costs"].size() >= 1);
    CHECK(first["tier_costs"][0]["tier"] == "raster");
    CHECK(first["tier_costs"][0]["ms_1_view_640x360"].get<double>() > 0.0);
    const std::string reason = first["tier_reason"];
    CHECK(reason.find("device type CPU: target 30 fps") != std::string::npos);
    // Tier auto on a CPU device: no rays enabled, so rt-shadows is not measured and says so.
    CHECK(reason.find("rt-shadows not calibrated") != std::string::npos);
    CHECK(reason.find(first["chosen_tier"].get<std::string>() + " ") != std::string::npos);
    CHECK(reason.find(" ms for 1 view at ") != std::string::npos);
    const auto second = capsJson(flags + " --views 4 --size 640x360");
    CHECK(second["calibration"]["source"] == "cache");
    CHECK(second["host_score"]["source"] == "calibration-cache");
    CHECK(second["host_score"]["score"] == first["host_score"]["score"]);
    CHECK(second["workload"]["views"] == 4);
    CHECK(second["tier_reason"].get<std::string>().find("4 views") != std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST_CASE("lantern caps --tier: forced when possible, refused with the reason when not") {
    const std::string exe = test::lanternProgram();
    const auto bogus = test::runProgram(exe + " caps --tier fastest");
    CHECK(bogus.exit_code == 2);
    CHECK(bogus.output.find("--tier 'fastest': expected raster, rt-shadows") != std::string::npos);
    // Every tier is in this build and lavapipe 25 has ray queries: restir-gi is not refused.
    const auto gi = capsJson("--tier restir-gi --no-calibration");
    const auto& gi_tiers = gi["devices"][gi["chosen_device"].get<size_t>()]["tiers"];
    REQUIRE(gi_tiers.size() == 4);
    CHECK(gi_tiers[3]["tier"] == "restir-gi");
    CHECK(gi_tiers[3]["possible"] == true);
    const auto dir = freshDir("lantern-caps-forced-test");
    const auto forced = capsJson("--tier raster --cache-dir " + dir.string());
    CHECK(forced["chosen_tier"] == "raster");
    CHECK(forced["forced"] == true);
    // Forced rt-shadows is calibrated like any other tier (lavapipe 25 has ray queries).
    const auto rt = capsJson("--tier rt-shadows --cache-dir " + dir.string());
    CHECK(rt["chosen_tier"] == "rt-shadows");
    CHECK(rt["rt_path"] == "ray-query");
    // A device made with rays calibrates the ReSTIR tiers too (lavapipe has ray queries).
    REQUIRE(rt["tier_costs"].size() == 4);
    CHECK(rt["tier_costs"][1]["tier"] == "rt-shadows");
    CHECK(rt["tier_costs"][2]["tier"] == "restir-di");
    CHECK(rt["tier_costs"][3]["tier"] == "restir-gi");
    CHECK(rt["tier_costs"][1]["ms_1_view_640x360"].get<double>() > 0.0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("lantern bench --tiers --json: per possible tier, 1 and 4 views per size") {
    const auto r = test::runProgram(test::lanternProgram() +
                                    " bench --tiers --json --frames 3 --sizes 160x90");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    CHECK(j["schema"] == "lantern.bench.tiers/1");
    REQUIRE(j["tiers"].size() == 4);
    for (const auto& t : j["tiers"]) {
        CHECK(!t["reason"].get<std::string>().empty());
        if (!t["possible"].get<bool>()) {
            CHECK(t["cases"].empty());
            continue;
        }
        REQUIRE(t["cases"].size() == 2);
        CHECK(t["cases"][0]["views"] == 1);
        CHECK(t["cases"][1]["views"] == 4);
        for (const auto& c : t["cases"]) {
            CHECK(c["width"] == 160);
            CHECK(c["host_frame_ms_median"].get<double>() > 0.0);
            CHECK(c["gpu_pass_ms_median"].contains("shadow"));
            // lavapipe is a CPU device: its passes are timed by fences (PassTiming).
            CHECK(c["pass_timing"] == "fences");
        }
    }
    CHECK(j["tiers"][0]["tier"] == "raster");
    CHECK(j["tiers"][0]["possible"] == true);
    // lavapipe 25 traces rays: rt-shadows is measured like raster, with its own passes.
    const auto& rt = j["tiers"][1];
    CHECK(rt["tier"] == "rt-shadows");
    CHECK(rt["possible"] == true);
    CHECK(rt["rt_path"] == "ray-query");
    REQUIRE(rt["cases"].size() == 2);
    CHECK(rt["cases"][0]["gpu_pass_ms_median"]["rt_shadow_rays_all_views"].get<double>() > 0.0);
    CHECK(rt["cases"][0]["gpu_pass_ms_median"].contains("tlas_build"));
    // restir-gi: its own passes' time beside restir-di's.
    const auto& gi = j["tiers"][3];
    CHECK(gi["tier"] == "restir-gi");
    CHECK(gi["possible"] == true);
    REQUIRE(gi["cases"].size() == 2);
    CHECK(gi["cases"][0]["gpu_pass_ms_median"]["restir_all_views"].get<double>() > 0.0);
    CHECK(gi["cases"][0]["gpu_pass_ms_median"]["restir_gi_all_views"].get<double>() > 0.0);
    // restir-di against the reference at equal rays per pixel: RIS alone vs the tier's reuse,
    // each frame alone; reuse must lower the error (the goal is 10x: the bench says).
    const auto& di = j["tiers"][2];
    CHECK(di["tier"] == "restir-di");
    REQUIRE(di["possible"] == true);
    REQUIRE(di.contains("restir"));
    // Each ReSTIR pass timed on its own (fences on lavapipe); the parts add up to the whole.
    REQUIRE(di["cases"].size() == 2);
    for (const auto& c : di["cases"]) {
        const auto& p = c["gpu_pass_ms_median"];
        INFO(p.dump());
        CHECK(p["restir_initial_all_views"].get<double>() > 0.0);
        CHECK(p["restir_spatial_all_views"].get<double>() > 0.0);
        // Medians of parts need not add to the median of the sum exactly: 25 % slack.
        CHECK(p["restir_initial_all_views"].get<double>() +
                  p["restir_spatial_all_views"].get<double>() ==
              doctest::Approx(p["restir_all_views"].get<double>()).epsilon(0.25));
    }
    const auto& rs = di["restir"];
    INFO(rs.dump());
    REQUIRE(rs["relmse_per_frame_restir"].size() == rs["frames"].get<size_t>());
    REQUIRE(rs["relmse_per_frame_ris"].size() == rs["frames"].get<size_t>());
    const double ris = rs["relmse_ris"].get<double>(), restir = rs["relmse_restir"].get<double>();
    CHECK(restir > 0.0);
    CHECK(rs["relmse_ratio"].get<double>() == doctest::Approx(ris / restir));
    CHECK(ris > restir);
    CHECK(di["relmse"].get<double>() == doctest::Approx(restir));
    // The rays, counted: at most one a pixel each side (equal rays), the three-ray design more.
    const double rays_ris = rs["rays_per_pixel_ris"].get<double>();
    CHECK(rays_ris > 0.0);
    CHECK(rays_ris <= 1.0);
    CHECK(rs["rays_per_pixel_restir"].get<double>() <= 1.0);
    CHECK(rs["rays_restir_over_ris"].get<double>() < 1.1);
    CHECK(rs["rays_per_pixel_restir_3rays"].get<double>() > rays_ris);
}
