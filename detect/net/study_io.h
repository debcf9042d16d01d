// The JSON study.cc reads and writes besides the split and the predictions (split_io.h, predictions_io.h): a
// study's report.json and the check that a study folder's split is the one made now. Internal to detect_net
// (study.cc), not meant for users and not installed. study_io.cc also defines study.h's StudyTitle, which writes the
// network's width as its JSON does.
#pragma once

#include <filesystem>
#include <string>

#include <grasp/detect/eval.h>
#include <grasp/detect/net/study.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/split.h>

namespace grasp::net {

// Writes a study's report.json: the grasp-eval/1 report of rep.eval (eval_io.h) with the study's "title", the config
// it ran ("config") and its "best_epochs", atomically (one-space indent, a final newline).
void SaveStudyReport(const std::filesystem::path& path, const StudyReport& rep, const TrainConfig& cfg);
// Reads a study's report.json back: its grasp-eval/1 report (InputError naming the file and the value's pointer),
// and its "title" into *title when it has one (*title is left as it is otherwise).
EvalReport LoadStudyReport(const std::filesystem::path& path, std::string* title);
// Whether the two splits write the same JSON (split_io.h).
bool SameSplitJson(const Split& a, const Split& b);

}  // namespace grasp::net
