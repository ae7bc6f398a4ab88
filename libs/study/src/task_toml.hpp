// [[objective]] and [[action]] tables of a study file: read and written by study.cpp's reader and writer.
#pragma once

#include <string>

#include "tava/study/task.hpp"
#include "toml_io.hpp"

namespace tava::study {

// The task of the study file's [[objective]] and [[action]] tables; nullopt when it has neither. Throws
// InvalidInput naming the key (one of the two without the other, a table's keys). Not validated (Task::validate).
std::optional<Task> read_task(toml_io::TableReader& top);
// The task as the tables that read_task reads back.
std::string task_toml(const Task& task);

}  // namespace tava::study
