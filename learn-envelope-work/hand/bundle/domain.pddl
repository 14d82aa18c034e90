(define (domain spot_erase_board-domain)
 (:requirements :strips :typing :negative-preconditions :action-costs)
 (:types
    location support movable door board - object
    chest cabinet - support
 )
 (:constants c1 - chest d1 - door f1 - cabinet)
 (:predicates
    (robot_at ?x1 - location)
    (near ?x1 - location ?x2 - object)
    (hand_empty)
    (holding ?x1 - movable)
    (on ?x1 - movable ?x2 - support)
    (accessible ?x1 - support)
    (dirty ?x1 - board)
    (state_closed ?x1 - object)
    (state_open ?x1 - object)
    (unmoved ?x1 - movable)
    (attached ?x1 - movable)
    (rests_on ?x1 - movable ?x2 - support)
    (link ?x1 - location ?x2 - location)
    (link_via_d1_open ?x1 - location ?x2 - location)
    (guarded_erase ?x1 - board ?x2 - movable ?x3 - location)
    (guarded_erase_1 ?x1 - board ?x2 - movable ?x3 - location)
 )
 (:functions (total-cost) - number)
 (:action goto
  :parameters (?to - location ?from - location)
  :precondition (and (robot_at ?from) (link ?from ?to))
  :effect (and (not (robot_at ?from)) (robot_at ?to) (increase (total-cost) 1)))
 (:action goto_via_d1_open
  :parameters (?to - location ?from - location)
  :precondition (and (robot_at ?from) (link_via_d1_open ?from ?to) (state_open d1))
  :effect (and (not (robot_at ?from)) (robot_at ?to) (increase (total-cost) 1)))
 (:action pick
  :parameters (?obj - movable ?src - support ?at - location)
  :precondition (and (hand_empty) (robot_at ?at) (near ?at ?src) (on ?obj ?src) (accessible ?src))
  :effect (and (holding ?obj) (not (hand_empty)) (not (on ?obj ?src)) (attached ?obj) (not (rests_on ?obj c1)) (not (rests_on ?obj f1)) (not (unmoved ?obj)) (increase (total-cost) 1)))
 (:action place
  :parameters (?obj - movable ?dst - support ?at - location)
  :precondition (and (holding ?obj) (robot_at ?at) (near ?at ?dst) (accessible ?dst))
  :effect (and (not (holding ?obj)) (hand_empty) (on ?obj ?dst) (not (attached ?obj)) (rests_on ?obj ?dst) (increase (total-cost) 1)))
 (:action opendrawer
  :parameters (?chest - chest ?at - location)
  :precondition (and (hand_empty) (robot_at ?at) (near ?at ?chest) (state_closed ?chest))
  :effect (and (accessible ?chest) (not (state_closed ?chest)) (state_open ?chest) (increase (total-cost) 1)))
 (:action opendoor
  :parameters (?door - door ?at - location)
  :precondition (and (hand_empty) (robot_at ?at) (near ?at ?door) (state_closed ?door))
  :effect (and (not (state_closed ?door)) (state_open ?door) (increase (total-cost) 1)))
 (:action closedoor
  :parameters (?door - door ?at - location)
  :precondition (and (hand_empty) (robot_at ?at) (near ?at ?door) (state_open ?door))
  :effect (and (not (state_open ?door)) (state_closed ?door) (increase (total-cost) 1)))
 (:action erase
  :parameters (?board - board ?eraser - movable ?at - location)
  :precondition (and (holding ?eraser) (dirty ?board) (robot_at ?at) (near ?at ?board) (not (guarded_erase ?board ?eraser ?at)))
  :effect (and (not (dirty ?board)) (increase (total-cost) 1)))
 (:action erase_guarded_1
  :parameters (?board - board ?eraser - movable ?at - location)
  :precondition (and (holding ?eraser) (dirty ?board) (robot_at ?at) (near ?at ?board) (guarded_erase_1 ?board ?eraser ?at) (not (state_open d1)))
  :effect (and (not (dirty ?board)) (increase (total-cost) 1)))
)
