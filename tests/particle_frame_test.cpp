// Particle cache files: what is written reads back bit for bit, with units and descriptions,
// and a failed write leaves neither a partial frame nor a temporary file.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstring>
#include <filesystem>

#include "io/particle_frame.h"
#include "solver/errors.h"

using namespace mmsim;
namespace fs = std::filesystem;

namespace {
ParticleFrame sampleFrame() {
    ParticleFrame f;
    f.sceneName = "roundtrip";
    f.frame = 7;
    f.time = 0.07;
    f.count = 5;
    f.materialNames = {"oil", "water"};
    f.sceneJson = R"({"name":"roundtrip"})";
    FrameField pos{{field::position, FieldType::Float32, 3, "m", "particle centre"}, {}};
    FrameField id{{field::id, FieldType::UInt32, 1, "1", "stable id"}, {}};
    FrameField mat{{field::material, FieldType::UInt32, 1, "1", "material index"}, {}};
    for (int i = 0; i < 5; ++i) {
        for (int k = 0; k < 3; ++k) {
            const float v = 0.1f * i - 0.37f * k + 1e-7f * i * k;
            uint32_t w;
            std::memcpy(&w, &v, 4);
            pos.words.push_back(w);
        }
        id.words.push_back(uint32_t(1000 + i));
        mat.words.push_back(uint32_t(i % 2));
    }
    f.fields = {pos, id, mat};
    return f;
}
}  // namespace

TEST_CASE("particle frames round-trip through HDF5", "[io][hdf5]") {
    const fs::path dir = fs::temp_directory_path() / "mmsim_frame_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ParticleFrame f = sampleFrame();
    const std::string path = framePath(dir.string(), f.sceneName, f.frame, ".h5");
    CHECK(fs::path(path).filename() == "roundtrip.0007.h5");
    writeParticleFrameHdf5(path, f);

    const ParticleFrame r = readParticleFrameHdf5(path);
    CHECK(r.sceneName == "roundtrip");
    CHECK(r.frame == 7);
    CHECK(r.time == Approx(0.07));
    CHECK(r.count == 5);
    CHECK(r.sceneJson == f.sceneJson);
    CHECK(r.materialNames == f.materialNames);
    REQUIRE(r.fields.size() == 3);
    for (const FrameField& written : f.fields) {
        auto it = std::find_if(r.fields.begin(), r.fields.end(),
                               [&](const FrameField& x) { return x.spec.name == written.spec.name; });
        REQUIRE(it != r.fields.end());
        CHECK(it->words == written.words);
        CHECK(it->spec.components == written.spec.components);
        CHECK(it->spec.type == written.spec.type);
        CHECK(it->spec.units == written.spec.units);
        CHECK(it->spec.description == written.spec.description);
    }
    // Only the finished file is left: no temporary names.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    CHECK(files == 1);
    fs::remove_all(dir);
}

TEST_CASE("a failed frame write is an I/O error and leaves nothing behind", "[io][hdf5]") {
    const fs::path dir = fs::temp_directory_path() / "mmsim_frame_test_missing_dir" / "not_there";
    fs::remove_all(dir.parent_path());
    try {
        writeParticleFrameHdf5((dir / "x.0000.h5").string(), sampleFrame());
        FAIL("the write succeeded");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::IoError);
        CHECK(std::string(e.what()).find("x.0000.h5") != std::string::npos);
    }
    CHECK_FALSE(fs::exists(dir));
}

TEST_CASE("frame file names are told from other files of the folder", "[unit][io]") {
    CHECK(frameNumberOf("dam.0042.h5", "dam", ".h5") == 42);
    CHECK(frameNumberOf("dam.12345.h5", "dam", ".h5") == 12345);
    CHECK(frameNumberOf("a.b.0007.ckpt.h5", "a.b", ".ckpt.h5") == 7);
    CHECK(frameNumberOf("dam.boundary.h5", "dam", ".h5") == -1);
    CHECK(frameNumberOf("dam.042.h5", "dam", ".h5") == -1);
    CHECK(frameNumberOf("dam.0042.vdb", "dam", ".h5") == -1);
    CHECK(frameNumberOf("dam2.0042.h5", "dam", ".h5") == -1);
    CHECK(frameNumberOf("dam.0042.h5.tmp", "dam", ".h5") == -1);
    CHECK(frameNumberOf("dam.0042.ckpt.h5", "dam", ".h5") == -1);
    CHECK(frameNumberOf(framePath("/out", "dam", 3, ".h5").substr(5), "dam", ".h5") == 3);
}
