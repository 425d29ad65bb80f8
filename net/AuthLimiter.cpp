// The PIN guess limit (see AuthLimiter.h).
#include "net/AuthLimiter.h"

#include <algorithm>

namespace lantern::net {

uint64_t AuthLimiter::refusedFor(const std::string& ip, uint64_t now_us) const {
    auto it = m_by_ip.find(ip);
    if (it == m_by_ip.end() || now_us >= it->second.locked_until_us) return 0;
    return it->second.locked_until_us - now_us;
}

void AuthLimiter::failed(const std::string& ip, uint64_t now_us) {
    auto [it, fresh] = m_by_ip.try_emplace(ip);
    if (fresh) {
        m_order.push_back(ip);
        if (m_order.size() > kAuthMaxAddresses) {
            m_by_ip.erase(m_order.front());
            m_order.pop_front();
        }
    }
    Entry& e = it->second;
    while (!e.failures.empty() && now_us - e.failures.front() >= kAuthFailureWindowUs)
        e.failures.pop_front();
    e.failures.push_back(now_us);
    if (e.failures.size() >= kAuthMaxFailures) {
        e.locked_until_us = now_us + kAuthLockoutUs;
        e.failures.clear();  // after the lockout, three more tries
    }
}

std::string ipOf(const std::string& address) {
    const size_t colon = address.rfind(':');
    return colon == std::string::npos ? address : address.substr(0, colon);
}

}  // namespace lantern::net
