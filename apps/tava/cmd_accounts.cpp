// `tava accounts add|list|remove|reset --db PATH|URL`: the admin accounts of a study database (libs/server's
// accounts.hpp; docs/deploy.md "The first owner account"). add and reset print a one-time password once: the
// first login with it must set a new password. Each change is written to the audit log (actor "command-line").
#include <iomanip>
#include <iostream>

#include "cli.hpp"
#include "tava/server/accounts.hpp"
#include "tava/store/open_store.hpp"

namespace tava::cli {

namespace {

struct Options {
  std::string db, name, role;
  bool json = false;
};

void audit(store::TrialStore& store, const std::string& action, const std::string& detail) {
  store.append_audit({0, "", "command-line", "local", action, detail, 0});
}

void print_password(const std::string& what, const std::string& name, const std::string& password) {
  std::cout << "tava accounts: " << what << " '" << name << "'; its one-time password (shown once, not stored; the "
            << "first login must set a new one):\n  " << password << "\n";
}

}  // namespace

void add_accounts_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("accounts", "the admin accounts of a study database: add, list, remove, reset");
  cmd->require_subcommand(1);
  const auto with_db = [](CLI::App* sub, const std::shared_ptr<Options>& opt, bool named) {
    sub->add_option("--db", opt->db, "SQLite database file, or postgresql://USER@HOST:PORT/DB (tava serve's --db)")
        ->required();
    if (named)
      sub->add_option("--name", opt->name, "the account's name (1 to 64 letters, digits, . _ - @)")->required();
    sub->add_flag("--json", opt->json, "print JSON");
  };

  auto add = std::make_shared<Options>();
  auto* add_cmd =
      cmd->add_subcommand("add", "add an account and print its one-time password (the first login must replace it)");
  with_db(add_cmd, add, true);
  add_cmd
      ->add_option("--role", add->role,
                   "owner (everything, also accounts and studies), researcher (also excludes, pilot links, agent "
                   "keys) or viewer (reads only)")
      ->required();
  add_cmd->callback([add] {
    const server::Role role = server::parse_role("--role", add->role);
    auto store = store::open_store(add->db);
    server::Accounts accounts(*store);
    const std::string password = accounts.add(add->name, role);
    audit(*store, "accounts add " + add->name, "{\"role\": \"" + std::string(server::to_string(role)) + "\"}");
    emit(add->json, {{"name", add->name}, {"role", server::to_string(role)}, {"password", password}},
         [&] { print_password("added " + std::string(server::to_string(role)), add->name, password); });
  });

  auto list = std::make_shared<Options>();
  auto* list_cmd = cmd->add_subcommand("list", "list the accounts: name, role, whether a one-time password is open");
  with_db(list_cmd, list, false);
  list_cmd->callback([list] {
    auto store = store::open_store(list->db);
    const auto all = server::Accounts(*store).list();
    nlohmann::json doc = nlohmann::json::array();
    for (const auto& a : all) {
      doc.push_back({{"name", a.name},
                     {"role", a.role},
                     {"must_change_password", a.must_change},
                     {"created_at", a.created_at},
                     {"password_set_at", a.password_set_at}});
    }
    emit(list->json, {{"accounts", doc}}, [&] {
      if (all.empty()) std::cout << "tava accounts: none yet (tava accounts add --db DB --name NAME --role owner)\n";
      for (const auto& a : all) {
        std::cout << std::left << std::setw(24) << a.name << " " << std::setw(10) << a.role << " "
                  << (a.must_change ? "one-time password not yet changed" : "password set " + a.password_set_at)
                  << "\n";
      }
    });
  });

  auto remove = std::make_shared<Options>();
  auto* remove_cmd = cmd->add_subcommand("remove", "remove an account (its sessions end at once)");
  with_db(remove_cmd, remove, true);
  remove_cmd->callback([remove] {
    auto store = store::open_store(remove->db);
    server::Accounts(*store).remove(remove->name);
    audit(*store, "accounts remove " + remove->name, "");
    emit(remove->json, {{"name", remove->name}, {"removed", true}},
         [&] { std::cout << "tava accounts: removed '" << remove->name << "'\n"; });
  });

  auto reset = std::make_shared<Options>();
  auto* reset_cmd = cmd->add_subcommand(
      "reset", "give an account a new one-time password (its sessions end; the next login must replace it)");
  with_db(reset_cmd, reset, true);
  reset_cmd->callback([reset] {
    auto store = store::open_store(reset->db);
    const std::string password = server::Accounts(*store).reset(reset->name);
    audit(*store, "accounts reset " + reset->name, "");
    emit(reset->json, {{"name", reset->name}, {"password", password}},
         [&] { print_password("reset", reset->name, password); });
  });
}

}  // namespace tava::cli
