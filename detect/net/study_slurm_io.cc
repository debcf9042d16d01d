#include <grasp/detect/net/study_slurm_io.h>

#include <grasp/core/io_util.h>
#include <grasp/detect/net/trainer_io.h>

namespace grasp::net {

void SaveStudyConfig(const std::filesystem::path& path, const TrainConfig& cfg) {
  WriteFileAtomic(path, ToJson(cfg).dump(2) + "\n");
}

}  // namespace grasp::net
